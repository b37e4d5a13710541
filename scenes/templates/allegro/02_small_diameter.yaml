hand: allegro
feix_id: 2
name: Small Diameter
generation: 0
q: [0.0, 1.522734, 1.621734, 1.228066, 0.0, 1.522734, 1.621734, 1.154442, 0.0, 1.522734, 1.621734, 1.228066, 0.75491, 0.219592,
  0.898947, 1.300065]
contacts:
- body: palm
  point: [-0.011875, 0.0, 0.0111]
  normal: [0.237821, -0.0, 0.971309]
- body: ff_distal
  point: [-0.018683, -0.038883, 0.024508]
  normal: [0.927265, 0.0, -0.374405]
- body: mf_distal
  point: [-0.018565, 0.0, 0.024281]
  normal: [0.933539, 0.0, -0.358475]
- body: rf_distal
  point: [-0.018683, 0.038883, 0.024508]
  normal: [0.927265, 0.0, -0.374405]
- body: th_distal
  point: [-0.007219, -0.057378, 0.030331]
  normal: [-0.232734, 0.0, -0.97254]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0095, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0095, 0.09]
  pos: [-0.009500000000000001, 0.0, 0.0208]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
