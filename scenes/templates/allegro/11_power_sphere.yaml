hand: allegro
feix_id: 11
name: Power Sphere
generation: 0
q: [0.0, 1.522734, 1.093758, 0.0, 0.0, 1.522734, 0.775838, 0.03264, 0.0, 1.522734, 1.093758, 0.0, 0.763365, 1.075734, 0.608936,
  1.47273]
contacts:
- body: palm
  point: [-0.036, 0.0, 0.0111]
  normal: [0.0, 0.0, 1.0]
- body: ff_medial
  point: [-0.019416, -0.028134, 0.064708]
  normal: [-0.448132, 0.760209, -0.470384]
- body: ff_distal
  point: [-0.026045, -0.027554, 0.068563]
  normal: [-0.275009, 0.761153, -0.587381]
- body: mf_medial
  point: [-0.008971, 0.0, 0.071381]
  normal: [-0.746656, 0.0, -0.66521]
- body: mf_distal
  point: [-0.018015, 0.0, 0.078716]
  normal: [-0.496833, 0.0, -0.867846]
- body: rf_medial
  point: [-0.019416, 0.028134, 0.064708]
  normal: [-0.448132, -0.760209, -0.470384]
- body: rf_distal
  point: [-0.026045, 0.027554, 0.068563]
  normal: [-0.275009, -0.761153, -0.587381]
- body: th_distal
  point: [-0.040751, -0.024354, 0.073651]
  normal: [0.131264, 0.672864, -0.728028]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (sphere [0.036], palm)
reference_object:
  kind: sphere
  size: [0.036]
  pos: [-0.036, 0.0, 0.047299999999999995]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
