hand: allegro
feix_id: 13
name: Precision Sphere
generation: 0
q: [-0.15, 0.635614, 0.69138, 0.623837, 0.0, 1.522734, 1.621733, 0.109303, 0.15, 1.073114, 0.42642, 0.112274, 1.308734, 0.445613,
  0.950977, -0.074734]
contacts:
- body: ff_distal
  point: [0.054574, -0.022679, 0.077587]
  normal: [-0.885388, 0.375756, -0.273669]
- body: mf_proximal
  point: [0.024143, -0.010064, 0.053724]
  normal: [0.048044, -0.0, 0.998845]
- body: mf_medial
  point: [0.019666, -0.010064, 0.063738]
  normal: [0.743526, 0.0, 0.668707]
- body: rf_medial
  point: [0.034813, 0.021776, 0.072144]
  normal: [-0.296806, -0.948398, -0.111568]
- body: th_distal
  point: [0.001576, -0.015107, 0.092342]
  normal: [0.689186, 0.149338, -0.709028]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.033372915449429205], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.033372915449429205]
  pos: [0.024848817966727728, -0.01006421882722085, 0.06839868385767081]
  quat: [1.0, 0.0, 0.0, 0.0]
