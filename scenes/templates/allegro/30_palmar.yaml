hand: allegro
feix_id: 30
name: Palmar
generation: 0
q: [0.0, 1.522734, 1.621734, 0.217076, 0.0, 1.522734, 1.621734, 0.217076, 0.0, 1.522734, 1.621734, 0.217076, 0.350266, 0.884503,
  1.140833, 1.403168]
contacts:
- body: palm
  point: [-0.005, 0.055134, 0.0111]
  normal: [0.0, 0.0, 1.0]
- body: ff_distal
  point: [-0.049067, -0.039342, 0.0355]
  normal: [0.0, 0.0, -1.0]
- body: mf_distal
  point: [-0.047007, 0.0, 0.0355]
  normal: [0.0, 0.0, -1.0]
- body: rf_distal
  point: [-0.049067, 0.039342, 0.0355]
  normal: [0.0, 0.0, -1.0]
- body: th_distal
  point: [-0.03336, -0.059875, 0.03441]
  normal: [0.159543, 0.043168, -0.986247]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [-0.035, 0.0, 0.0233]
  quat: [1.0, 0.0, 0.0, 0.0]
