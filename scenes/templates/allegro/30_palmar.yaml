hand: allegro
feix_id: 30
name: Palmar
generation: 0
q: [0.0, 0.877253, 1.621734, 1.270581, 0.0, 1.284742, 1.621734, 0.709668, 0.0, 0.877253, 1.621734, 1.270581, 0.350267, 0.643304,
  1.07016, 1.196204]
contacts:
- body: palm
  point: [-0.02375, 0.0, 0.0111]
  normal: [0.0, 0.0, 1.0]
- body: ff_proximal
  point: [0.010388, -0.058346, 0.011455]
  normal: [-1.0, 0.0, 0.0]
- body: ff_distal
  point: [-0.006691, -0.043049, 0.035648]
  normal: [0.0, 0.0, -1.0]
- body: mf_proximal
  point: [0.011508, 0.0, 0.015717]
  normal: [-1.0, 0.0, 0.0]
- body: mf_distal
  point: [-0.029821, 0.0, 0.03554]
  normal: [0.0, 0.0, -1.0]
- body: rf_proximal
  point: [0.010388, 0.058346, 0.011455]
  normal: [-1.0, 0.0, 0.0]
- body: rf_distal
  point: [-0.006691, 0.043049, 0.035648]
  normal: [0.0, 0.0, -1.0]
- body: th_distal
  point: [-0.021872, -0.060175, 0.035376]
  normal: [0.0, 0.0, -1.0]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [-0.019999999999999997, 0.0, 0.0233]
  quat: [1.0, 0.0, 0.0, 0.0]
