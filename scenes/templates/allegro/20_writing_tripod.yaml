hand: allegro
feix_id: 20
name: Writing Tripod
generation: 0
q: [0.0, 1.522734, 0.308036, -0.139734, 0.0, 1.134436, 1.208191, 1.140396, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.166701,
  0.546228, -0.074734]
contacts:
- body: palm
  point: [0.0, 0.009536, 0.0111]
  normal: [0.802858, 0.0, 0.596171]
- body: ff_distal
  point: [-0.00707, -0.043016, 0.112442]
  normal: [-0.981982, 0.174716, -0.072009]
- body: mf_distal
  point: [0.000525, -0.01375, 0.064176]
  normal: [-0.818569, -0.439225, -0.37017]
- body: th_distal
  point: [-0.018348, -0.047133, 0.123762]
  normal: [0.96354, -0.26681, 0.020081]
required_groups: [index, middle, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.004497105598449708, 0.066], pad:index)
reference_object:
  kind: capsule
  size: [0.004497105598449708, 0.066]
  pos: [-0.005020460035496367, -0.021049964381272483, 0.07223331307162209]
  quat: [0.9679701375828952, 0.23938289012906044, -0.0756944163146079, 0.0]
