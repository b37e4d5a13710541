hand: allegro
feix_id: 27
name: Quadpod
generation: 0
q: [0.0, 0.722202, 0.781895, 0.721385, 0.0, 1.522734, 1.208498, 0.868646, 0.0, 1.37046, 1.45956, 1.37766, 1.308734, 0.306599,
  0.928867, -0.074734]
contacts:
- body: ff_distal
  point: [0.041459, -0.03346, 0.080735]
  normal: [-0.649215, 0.684234, -0.332181]
- body: mf_proximal
  point: [0.021235, -0.013004, 0.053864]
  normal: [0.048044, 0.0, 0.998845]
- body: mf_medial
  point: [0.019414, -0.013004, 0.064747]
  normal: [0.398941, 0.0, 0.916977]
- body: th_distal
  point: [0.002266, -0.022988, 0.091168]
  normal: [0.657343, 0.331753, -0.676639]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.029696123687389372], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029696123687389372]
  pos: [0.02204977919589822, -0.013003672254440227, 0.07080428743923436]
  quat: [1.0, 0.0, 0.0, 0.0]
