hand: shadow
feix_id: 2
name: Small Diameter
generation: 0
q: [0.0, 0.0, 0.0, 1.225657, 1.172699, 1.172699, 0.0, 1.405045, 1.110509, 1.110509, 0.0, 1.225657, 1.172699, 1.172699, 0.087266,
  0.0, 0.0, 0.087266, 0.087266, -0.128143, 0.651285, 0.001713, -0.025179, 1.415514]
contacts:
- body: palm
  point: [0.08225, -0.01, 0.011]
  normal: [-0.253758, -0.0, 0.967268]
- body: ffproximal
  point: [0.093636, -0.033, 0.022807]
  normal: [-0.962716, -0.0, 0.270514]
- body: ffdistal
  point: [0.075765, -0.033, 0.043274]
  normal: [0.137737, 0.0, -0.990469]
- body: mfproximal
  point: [0.094248, -0.011, 0.026142]
  normal: [-0.997888, -0.0, 0.064959]
- body: mfdistal
  point: [0.074196, -0.011, 0.043127]
  normal: [0.232311, 0.0, -0.972642]
- body: rfproximal
  point: [0.093636, 0.011, 0.022807]
  normal: [-0.962716, -0.0, 0.270514]
- body: rfdistal
  point: [0.075765, 0.011, 0.043274]
  normal: [0.137737, 0.0, -0.990469]
- body: lfknuckle
  point: [0.080014, 0.038307, 0.011387]
  normal: [-0.126372, -0.0, 0.991983]
- body: thmiddle
  point: [0.065778, -0.070073, 0.037848]
  normal: [0.753985, 0.0, -0.656892]
- body: thdistal
  point: [0.073629, -0.071759, 0.043611]
  normal: [0.25738, 0.0, -0.96631]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.016, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.016, 0.09]
  pos: [0.078, -2.940659428679951e-05, 0.0272]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
