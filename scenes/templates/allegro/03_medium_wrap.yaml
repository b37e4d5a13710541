hand: allegro
feix_id: 3
name: Medium Wrap
generation: 0
q: [0.0, 1.522734, 0.899566, 0.376897, 0.0, 1.522734, 0.973078, 0.074364, 0.0, 1.522734, 0.899566, 0.376897, 0.350266, 1.075734,
  0.137453, 1.105849]
contacts:
- body: palm
  point: [-0.03, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_medial
  point: [-0.01006, -0.056557, 0.063981]
  normal: [-0.660274, 0.0, -0.751025]
- body: ff_distal
  point: [-0.022731, -0.041899, 0.070612]
  normal: [-0.240699, 0.0, -0.9706]
- body: mf_medial
  point: [-0.011825, 0.01375, 0.065419]
  normal: [-0.601822, 0.0, -0.79863]
- body: mf_distal
  point: [-0.021801, 0.0, 0.070366]
  normal: [-0.271488, 0.0, -0.962442]
- body: rf_medial
  point: [-0.01006, 0.056557, 0.063981]
  normal: [-0.660274, 0.0, -0.751025]
- body: rf_distal
  point: [-0.022731, 0.041899, 0.070612]
  normal: [-0.240699, 0.0, -0.9706]
- body: th_distal
  point: [-0.050242, -0.110464, 0.050157]
  normal: [0.672142, 0.679508, -0.294099]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.03, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.03, 0.09]
  pos: [-0.03, 0.0, 0.041299999999999996]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
