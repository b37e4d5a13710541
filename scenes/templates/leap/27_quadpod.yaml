hand: leap
feix_id: 27
name: Quadpod
generation: 0
q: [0.77248, 0.0, 0.602354, 0.479002, 0.515241, 0.0, 0.342837, 0.26987, 0.746911, 0.0, 0.626292, 0.758297, 1.942456, 0.133994,
  1.382685, -1.044873]
contacts:
- body: if_md
  point: [0.024167, 0.0092, 0.075934]
  normal: [-0.300452, 0.950138, 0.083466]
- body: mf_px
  point: [0.030517, 0.037799, 0.051263]
  normal: [-0.492744, -3.0e-06, 0.870174]
- body: mf_md
  point: [0.040301, 0.037799, 0.062692]
  normal: [-0.847707, -3.0e-06, 0.530465]
- body: rf_md
  point: [0.025059, 0.066, 0.074974]
  normal: [-0.330084, -0.936876, 0.11536]
- body: th_ds
  point: [-0.012832, 0.037874, 0.089054]
  normal: [0.934958, -0.002484, -0.35475]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.029900464057922363], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029900464057922363]
  pos: [0.015123351401389783, 0.037799267079849846, 0.07844678771421432]
  quat: [1.0, 0.0, 0.0, 0.0]
