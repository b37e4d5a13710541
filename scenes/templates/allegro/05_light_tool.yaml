hand: allegro
feix_id: 5
name: Light Tool
generation: 0
q: [0.0, 1.522734, 1.621734, 0.356135, 0.0, 1.512572, 1.621734, 0.816569, 0.0, 0.189439, 1.621734, 1.530734, 0.897528, 0.156865,
  0.642411, 1.576816]
contacts:
- body: palm
  point: [-0.011875, 0.0, 0.0111]
  normal: [-0.00816, 0.004126, 0.999958]
- body: ff_distal
  point: [-0.038539, -0.043381, 0.034894]
  normal: [0.298134, -0.150742, -0.942546]
- body: mf_proximal
  point: [0.008605, 0.01375, 0.022666]
  normal: [-0.891208, 0.450611, 0.051949]
- body: mf_distal
  point: [-0.024257, -0.003106, 0.030991]
  normal: [0.694692, -0.351249, -0.627715]
- body: rf_proximal
  point: [0.018363, 0.059044, 0.010896]
  normal: [-0.032664, 0.016516, 0.99933]
- body: rf_distal
  point: [0.023012, 0.049907, 0.032804]
  normal: [-0.603529, 0.305155, -0.736637]
- body: th_medial
  point: [-0.054713, -0.06572, 0.032053]
  normal: [0.620316, -0.313643, -0.718913]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [-0.011999999999999997, 0.0, 0.0233]
  quat: [0.7071067811865476, -0.6310311256350271, 0.31906068150085637, 0.0]
