hand: allegro
feix_id: 13
name: Precision Sphere
generation: 0
q: [-0.15, 0.636368, 0.692167, 0.62461, 0.0, 0.644459, 0.686359, 0.04626, 0.15, 1.075296, 0.434002, 0.121559, 1.308734, 0.445613,
  0.950977, -0.074734]
contacts:
- body: ff_distal
  point: [0.054467, -0.022668, 0.077599]
  normal: [-0.882956, 0.37764, -0.278884]
- body: mf_medial
  point: [0.057031, -0.010054, 0.060439]
  normal: [-0.971343, -0.0, 0.237681]
- body: rf_medial
  point: [0.034447, 0.021738, 0.072185]
  normal: [-0.283584, -0.951806, -0.116809]
- body: th_distal
  point: [0.001582, -0.015111, 0.092348]
  normal: [0.689247, 0.148985, -0.709043]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.03320208162920089], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.03320208162920089]
  pos: [0.024974367044571875, -0.010054302887240404, 0.06828325726922349]
  quat: [1.0, 0.0, 0.0, 0.0]
