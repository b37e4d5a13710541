hand: allegro
feix_id: 5
name: Light Tool
generation: 0
q: [0.0, 1.522734, 1.621734, 0.498302, 0.0, 1.517175, 1.621734, 0.978483, 0.0, 0.164177, 1.621734, 1.530734, 0.987069, 0.277068,
  0.918487, 1.6076]
contacts:
- body: palm
  point: [-0.011875, 0.0, 0.0111]
  normal: [0.101675, -0.051409, 0.993488]
- body: ff_distal
  point: [-0.037438, -0.043477, 0.03165]
  normal: [0.36552, -0.184814, -0.912271]
- body: mf_proximal
  point: [0.008428, 0.01375, 0.021288]
  normal: [-0.891391, 0.450703, 0.047843]
- body: mf_distal
  point: [-0.022819, -0.003106, 0.026825]
  normal: [0.79052, -0.399701, -0.464023]
- body: rf_proximal
  point: [0.018635, 0.059068, 0.010771]
  normal: [0.052646, -0.026619, 0.998258]
- body: th_distal
  point: [-0.017709, -0.029415, 0.030029]
  normal: [-0.570392, 0.2884, -0.769076]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0105, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0105, 0.09]
  pos: [-0.010500000000000002, 0.0, 0.0218]
  quat: [0.7071067811865476, -0.6310311256350271, 0.31906068150085637, 0.0]
