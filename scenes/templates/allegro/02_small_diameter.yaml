hand: allegro
feix_id: 2
name: Small Diameter
generation: 0
q: [0.0, 1.522734, 1.621734, 0.204141, 0.0, 1.522734, 1.621734, 0.092043, 0.0, 1.522734, 1.621734, 0.204141, 0.718821, 0.480232,
  0.732494, 1.378869]
contacts:
- body: palm
  point: [-0.011875, 0.0, 0.0111]
  normal: [-0.246756, -0.0, 0.969078]
- body: ff_medial
  point: [-0.016064, -0.042229, 0.044041]
  normal: [0.003813, 0.0, -0.999993]
- body: ff_distal
  point: [-0.022901, -0.041631, 0.042071]
  normal: [0.423262, 0.0, -0.906007]
- body: mf_medial
  point: [-0.018677, 0.0, 0.044027]
  normal: [0.158043, 0.0, -0.987432]
- body: mf_distal
  point: [-0.022043, 0.0, 0.042373]
  normal: [0.372109, 0.0, -0.928189]
- body: rf_medial
  point: [-0.016064, 0.042229, 0.044041]
  normal: [0.003813, 0.0, -0.999993]
- body: rf_distal
  point: [-0.022901, 0.041631, 0.042071]
  normal: [0.423262, 0.0, -0.906007]
- body: th_distal
  point: [-0.020452, -0.062974, 0.042864]
  normal: [0.275004, 0.0, -0.961443]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.016, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.016, 0.09]
  pos: [-0.016, 0.0, 0.027299999999999998]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
