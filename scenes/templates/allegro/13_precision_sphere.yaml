hand: allegro
feix_id: 13
name: Precision Sphere
generation: 0
q: [-0.15, 0.63475, 0.690476, 0.62295, 0.0, 0.64398, 0.685848, 0.046225, 0.15, 1.070707, 0.418055, 0.102029, 1.308734, 0.445613,
  0.950977, -0.074734]
contacts:
- body: ff_distal
  point: [0.054697, -0.022692, 0.077573]
  normal: [-0.888137, 0.373584, -0.267669]
- body: mf_medial
  point: [0.05711, -0.010076, 0.060569]
  normal: [-0.971107, -0.0, 0.238644]
- body: rf_medial
  point: [0.035217, 0.021819, 0.072094]
  normal: [-0.311341, -0.944429, -0.105457]
- body: th_distal
  point: [0.001568, -0.015103, 0.092336]
  normal: [0.689114, 0.149751, -0.709011]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.033571644783020015], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.033571644783020015]
  pos: [0.02470276793670696, -0.010075753944457045, 0.06853295849351365]
  quat: [1.0, 0.0, 0.0, 0.0]
