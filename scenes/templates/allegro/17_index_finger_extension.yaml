hand: allegro
feix_id: 17
name: Index Finger Extension
generation: 0
q: [0.0, 0.152273, 0.162173, 0.153073, 0.0, 1.522734, 1.621734, 1.011247, 0.0, 1.522734, 1.621734, 1.091334, 0.82363, 0.256411,
  0.895176, 1.334741]
contacts:
- body: palm
  point: [-0.011875, 0.0, 0.0111]
  normal: [0.077888, -0.0, 0.996962]
- body: mf_distal
  point: [-0.02067, 0.0, 0.027959]
  normal: [0.863046, 0.0, -0.505125]
- body: rf_distal
  point: [-0.020763, 0.041818, 0.027885]
  normal: [0.867987, 0.0, -0.496587]
- body: th_distal
  point: [-0.015917, -0.059888, 0.032363]
  normal: [0.439051, 0.0, -0.898462]
required_groups: [middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.011, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.011, 0.09]
  pos: [-0.010999999999999996, 0.0, 0.0223]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
