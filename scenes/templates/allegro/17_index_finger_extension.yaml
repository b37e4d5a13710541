hand: allegro
feix_id: 17
name: Index Finger Extension
generation: 0
q: [0.0, 0.152273, 0.162173, 0.153073, 0.0, 1.522734, 1.621734, 0.358182, 0.0, 1.522734, 1.621734, 0.472081, 0.723302, 0.493377,
  0.834706, 1.334175]
contacts:
- body: palm
  point: [-0.015, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: mf_distal
  point: [-0.021776, 0.0, 0.039906]
  normal: [0.445778, 0.0, -0.895143]
- body: rf_distal
  point: [-0.022738, 0.041111, 0.039383]
  normal: [0.50908, 0.0, -0.86072]
- body: th_distal
  point: [-0.018194, -0.057987, 0.041149]
  normal: [0.210272, 0.0, -0.977643]
required_groups: [middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.015, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.015, 0.09]
  pos: [-0.015, 0.0, 0.0263]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
