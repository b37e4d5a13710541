hand: allegro
feix_id: 2
name: Small Diameter
generation: 0
q: [0.0, 1.522734, 1.621734, 0.204141, 0.0, 1.522734, 1.621734, 0.092043, 0.0, 1.522734, 1.621734, 0.204141, 0.718821, 0.480232,
  0.732494, 1.378869]
contacts:
- body: palm
  point: [-0.016, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_medial
  point: [-0.016048, -0.028428, 0.044038]
  normal: [0.002885, 0.0, -0.999996]
- body: ff_distal
  point: [-0.02384, -0.041041, 0.041476]
  normal: [0.483969, 0.0, -0.875085]
- body: mf_medial
  point: [-0.016048, 0.01375, 0.044035]
  normal: [0.002874, 0.0, -0.999996]
- body: mf_distal
  point: [-0.022701, 0.0, 0.042049]
  normal: [0.41365, 0.0, -0.910436]
- body: rf_medial
  point: [-0.016048, 0.028428, 0.044038]
  normal: [0.002885, 0.0, -0.999996]
- body: rf_distal
  point: [-0.02384, 0.041041, 0.041476]
  normal: [0.483969, 0.0, -0.875085]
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
