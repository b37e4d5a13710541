hand: allegro
feix_id: 5
name: Light Tool
generation: 0
q: [0.0, 1.522734, 1.621734, 0.356135, 0.0, 1.512572, 1.621734, 0.816569, 0.0, 0.189439, 1.621734, 1.530734, 0.897528, 0.156865,
  0.642411, 1.576816]
contacts:
- body: palm
  point: [-0.040567, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_distal
  point: [-0.038339, -0.041959, 0.034611]
  normal: [0.334455, -0.169106, -0.927115]
- body: mf_proximal
  point: [0.008605, 0.01375, 0.022666]
  normal: [-0.891208, 0.450611, 0.051949]
- body: mf_distal
  point: [-0.024498, -0.004124, 0.031205]
  normal: [0.679706, -0.343671, -0.647989]
- body: rf_proximal
  point: [0.020979, 0.059273, 0.011399]
  normal: [-0.19644, 0.099324, 0.975472]
- body: rf_distal
  point: [0.02299, 0.049928, 0.03283]
  normal: [-0.601557, 0.304158, -0.738659]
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
