hand: shadow
feix_id: 1
name: Large Diameter
generation: 0
q: [0.0, 0.0, 0.0, 0.848233, 0.654235, 0.654235, 0.0, 0.969112, 0.598472, 0.598472, 0.0, 0.848233, 0.654235, 0.654235, 0.087266,
  0.0, 0.257287, 1.023211, 1.023211, -0.676169, 1.053946, 0.111462, 0.08942, 0.985311]
contacts:
- body: palm
  point: [0.0705, -0.01, 0.011]
  normal: [0.114047, -0.0, 0.993475]
- body: ffproximal
  point: [0.104782, -0.033, 0.024705]
  normal: [-0.759657, -0.0, 0.650324]
- body: ffdistal
  point: [0.110039, -0.033, 0.068078]
  normal: [-0.890751, 0.0, -0.454492]
- body: mfproximal
  point: [0.107995, -0.011, 0.029001]
  normal: [-0.841327, -0.0, 0.540527]
- body: mfdistal
  point: [0.108654, -0.011, 0.070413]
  normal: [-0.857259, 0.0, -0.514886]
- body: rfproximal
  point: [0.104782, 0.011, 0.024705]
  normal: [-0.759657, -0.0, 0.650324]
- body: rfdistal
  point: [0.110039, 0.011, 0.068078]
  normal: [-0.890751, 0.0, -0.454492]
- body: lfknuckle
  point: [0.081513, 0.038304, 0.011462]
  normal: [-0.165792, -0.0, 0.986161]
- body: lfproximal
  point: [0.088461, 0.032166, 0.013354]
  normal: [-0.343151, -0.0, 0.93928]
- body: lfdistal
  point: [0.114063, 0.029314, 0.053837]
  normal: [-0.995693, 0.0, -0.092707]
- body: thhub
  point: [0.037387, -0.061358, 0.036598]
  normal: [0.940394, -0.0, 0.340086]
- body: thmiddle
  point: [0.035856, -0.073043, 0.04679]
  normal: [0.996227, -0.0, 0.086783]
- body: thdistal
  point: [0.039367, -0.079858, 0.066728]
  normal: [0.907166, 0.0, -0.420773]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.039, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.039, 0.09]
  pos: [0.075, -2.940659428679951e-05, 0.050199999999999995]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
