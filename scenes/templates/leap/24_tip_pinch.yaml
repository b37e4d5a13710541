hand: leap
feix_id: 24
name: Tip Pinch
generation: 0
q: [1.424652, 0.0, 0.475101, 0.041133, 1.178503, 0.0, 0.988753, 1.075103, 1.178503, 0.0, 0.988753, 1.075103, 1.470997, 0.038503,
  0.895639, -1.252734]
contacts:
- body: if_ds
  point: [-0.033551, -0.0076, 0.131369]
  normal: [-0.932293, -3.0e-06, -0.361704]
- body: th_ds
  point: [-0.050368, -0.00761, 0.12495]
  normal: [0.936223, 0.001117, 0.351406]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (sphere [0.008900344848632814], pad:index)
reference_object:
  kind: sphere
  size: [0.008900344848632814]
  pos: [-0.04203493852401947, -0.007599866469615567, 0.12807750326993345]
  quat: [1.0, 0.0, 0.0, 0.0]
