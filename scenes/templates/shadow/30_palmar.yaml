hand: shadow
feix_id: 30
name: Palmar
generation: 0
q: [0.0, 0.0, 0.0, 0.198979, 1.483534, 1.483534, 0.0, 0.302737, 1.483534, 1.483534, 0.0, 0.198979, 1.483534, 1.483534, 0.087266,
  0.0, 0.0, 0.087266, 0.087266, -0.279428, 1.095308, -0.122134, 0.610834, 1.483534]
contacts:
- body: palm
  point: [0.0705, -0.01, 0.011]
  normal: [0.0, 0.0, 1.0]
- body: ffproximal
  point: [0.102043, -0.033, 0.010601]
  normal: [0.0, 0.0, 1.0]
- body: mfproximal
  point: [0.104908, -0.011, 0.011274]
  normal: [-0.298134, 0.0, 0.954524]
- body: rfproximal
  point: [0.102043, 0.011, 0.010601]
  normal: [0.0, 0.0, 1.0]
- body: lfknuckle
  point: [0.089003, 0.038291, 0.011837]
  normal: [0.0, 0.0, 1.0]
- body: lfproximal
  point: [0.094956, 0.032224, 0.012705]
  normal: [0.0, 0.0, 1.0]
- body: thproximal
  point: [0.043736, -0.047374, 0.032144]
  normal: [1.0, 0.0, 0.0]
- body: thhub
  point: [0.043177, -0.055716, 0.036544]
  normal: [0.0, 0.0, -1.0]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [0.07400000000000001, -2.940659428679951e-05, 0.0232]
  quat: [1.0, 0.0, 0.0, 0.0]
