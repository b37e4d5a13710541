hand: shadow
feix_id: 3
name: Medium Wrap
generation: 0
q: [0.0, 0.0, 0.0, 1.352107, 0.571037, 0.571037, 0.0, 1.463792, 0.391536, 0.391536, 0.0, 1.352107, 0.571037, 0.571037, 0.087266,
  0.0, 0.958492, 0.855392, 0.855392, -0.805975, 1.077093, -0.034264, 0.116132, 1.463547]
contacts:
- body: palm
  point: [0.05875, -0.01, 0.011]
  normal: [0.171272, -0.0, 0.985224]
- body: ffproximal
  point: [0.093374, -0.033, 0.034167]
  normal: [-0.972509, -0.0, 0.232864]
- body: ffmiddle
  point: [0.092002, -0.033, 0.052554]
  normal: [-0.926713, 0.0, -0.375769]
- body: mfproximal
  point: [0.094003, -0.011, 0.03775]
  normal: [-0.993452, -0.0, 0.114249]
- body: mfmiddle
  point: [0.093063, -0.011, 0.049415]
  normal: [-0.962298, 0.0, -0.271999]
- body: rfproximal
  point: [0.093374, 0.011, 0.034167]
  normal: [-0.972509, -0.0, 0.232864]
- body: rfmiddle
  point: [0.092002, 0.011, 0.052554]
  normal: [-0.926713, 0.0, -0.375769]
- body: lfproximal
  point: [0.089999, 0.031278, 0.025797]
  normal: [-0.860341, -0.0, 0.509718]
- body: lfdistal
  point: [0.083283, 0.028477, 0.064761]
  normal: [-0.633351, 0.0, -0.773864]
- body: thproximal
  point: [0.035742, -0.055939, 0.029183]
  normal: [0.920239, -0.0, 0.391358]
- body: thhub
  point: [0.034625, -0.064421, 0.032336]
  normal: [0.957363, -0.0, 0.288887]
- body: thmiddle
  point: [0.033843, -0.072492, 0.039816]
  normal: [0.998948, -0.0, 0.04585]
- body: thdistal
  point: [0.038474, -0.082012, 0.058274]
  normal: [0.831206, 0.0, -0.555965]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.03, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.03, 0.09]
  pos: [0.064, -2.940659428679951e-05, 0.0412]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
