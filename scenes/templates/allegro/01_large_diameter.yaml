hand: allegro
feix_id: 1
name: Large Diameter
generation: 0
q: [0.0, 1.410362, 0.21224, 1.018614, 0.0, 1.47997, 0.089984, 1.096018, 0.0, 1.410362, 0.21224, 1.018614, 0.350266, 1.075734,
  -0.101734, 0.995875]
contacts:
- body: palm
  point: [-0.033, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_proximal
  point: [0.011624, -0.058454, 0.049106]
  normal: [-0.987254, -0.0, 0.159155]
- body: ff_medial
  point: [0.01214, -0.0585, 0.058632]
  normal: [-0.998669, 0.0, -0.051586]
- body: ff_distal
  point: [-0.010036, -0.04329, 0.095232]
  normal: [-0.508049, 0.0, -0.861328]
- body: mf_proximal
  point: [0.012014, 0.01375, 0.0522]
  normal: [-0.995878, -0.0, 0.090702]
- body: mf_medial
  point: [0.0122, 0.01375, 0.056262]
  normal: [-1.0, -0.0, 0.000843]
- body: mf_distal
  point: [-0.009887, 0.0, 0.095144]
  normal: [-0.511346, 0.0, -0.859375]
- body: rf_proximal
  point: [0.011624, 0.058454, 0.049106]
  normal: [-0.987254, -0.0, 0.159155]
- body: rf_medial
  point: [0.01214, 0.0585, 0.058632]
  normal: [-0.998669, 0.0, -0.051586]
- body: rf_distal
  point: [-0.010036, 0.04329, 0.095232]
  normal: [-0.508049, 0.0, -0.861328]
- body: th_distal
  point: [-0.058074, -0.124962, 0.04279]
  normal: [0.55602, 0.775296, 0.299597]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.045, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.045, 0.09]
  pos: [-0.033, 0.0, 0.056299999999999996]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
