hand: allegro
feix_id: 3
name: Medium Wrap
generation: 0
q: [0.0, 1.522734, 0.899566, 0.376897, 0.0, 1.522734, 0.973078, 0.074364, 0.0, 1.522734, 0.899566, 0.376897, 0.350266, 1.075734,
  0.137453, 1.105849]
contacts:
- body: palm
  point: [-0.035625, 0.0, 0.0111]
  normal: [0.183109, -0.0, 0.983093]
- body: ff_medial
  point: [-0.011534, -0.052978, 0.06554]
  normal: [-0.605987, 0.0, -0.795474]
- body: ff_distal
  point: [-0.023856, -0.041548, 0.070956]
  normal: [-0.202865, 0.0, -0.979207]
- body: mf_medial
  point: [-0.009204, 0.0, 0.063444]
  normal: [-0.684579, 0.0, -0.728939]
- body: mf_distal
  point: [-0.020676, 0.0, 0.070106]
  normal: [-0.307937, 0.0, -0.951407]
- body: rf_medial
  point: [-0.011534, 0.052978, 0.06554]
  normal: [-0.605987, 0.0, -0.795474]
- body: rf_distal
  point: [-0.023856, 0.041548, 0.070956]
  normal: [-0.202865, 0.0, -0.979207]
- body: th_distal
  point: [-0.049881, -0.110508, 0.050879]
  normal: [0.659913, 0.68075, -0.317954]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.03, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.03, 0.09]
  pos: [-0.03, 0.0, 0.041299999999999996]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
