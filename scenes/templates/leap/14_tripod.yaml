hand: leap
feix_id: 14
name: Tripod
generation: 0
q: [1.109173, 0.1, 0.533897, 0.25125, 1.101583, -0.1, 0.542429, 0.256865, 1.178503, 0.0, 0.988753, 1.075103, 1.725791, -0.041246,
  1.013867, -1.252734]
contacts:
- body: if_ds
  point: [-0.006586, 0.004984, 0.131213]
  normal: [-0.804467, 0.506774, -0.309859]
- body: mf_ds
  point: [-0.006579, 0.02528, 0.131318]
  normal: [-0.804786, -0.503009, -0.315121]
- body: th_ds
  point: [-0.042074, 0.015231, 0.120209]
  normal: [0.970781, -0.003085, 0.239947]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.019899996757507324], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.019899996757507324]
  pos: [-0.022755589117670467, 0.015169846501249674, 0.12498442068816287]
  quat: [1.0, 0.0, 0.0, 0.0]
