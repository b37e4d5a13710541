hand: leap
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.647208, -0.15, 0.557632, 0.681288, 0.473369, 0.0, 0.340549, 0.266497, 1.92846, 0.15, 1.61796, 1.75926, 1.775211, 0.183047,
  1.325175, -0.984076]
contacts:
- body: if_md
  point: [0.033869, 0.005268, 0.073167]
  normal: [-0.478159, 0.821915, 0.309547]
- body: mf_md
  point: [0.04214, 0.033296, 0.060664]
  normal: [-0.729252, -3.0e-06, 0.684245]
- body: th_ds
  point: [-0.013847, 0.029886, 0.096012]
  normal: [0.926543, 0.100573, -0.362495]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.03390042495727538], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.03390042495727538]
  pos: [0.0175634598361566, 0.0332953990444147, 0.08372306761805758]
  quat: [1.0, 0.0, 0.0, 0.0]
