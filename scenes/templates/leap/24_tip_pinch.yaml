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
  point: [-0.050369, -0.00761, 0.124952]
  normal: [0.936223, 0.001118, 0.351406]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (sphere [0.008660491514203223], pad:index)
reference_object:
  kind: sphere
  size: [0.008660491514203223]
  pos: [-0.041811324942089445, -0.007599865849356559, 0.12816425918047003]
  quat: [1.0, 0.0, 0.0, 0.0]
