hand: shadow
feix_id: 17
name: Index Finger Extension
generation: 0
q: [0.0, 0.0, 0.0, 0.148353, 0.148353, 0.148353, 0.0, 1.398309, 1.157405, 1.157405, 0.0, 1.211005, 1.21834, 1.21834, 0.087266,
  0.0, 0.0, 0.087266, 0.087266, 0.023122, 0.671993, -0.000941, 0.056189, 1.48353]
contacts:
- body: palm
  point: [0.08225, -0.01, 0.011]
  normal: [-0.20909, -0.0, 0.977896]
- body: mfproximal
  point: [0.094424, -0.011, 0.026174]
  normal: [-0.999999, -0.0, 0.001704]
- body: mfdistal
  point: [0.075351, -0.011, 0.04127]
  normal: [0.235324, 0.0, -0.971917]
- body: rfproximal
  point: [0.092562, 0.011, 0.01908]
  normal: [-0.885399, -0.0, 0.464831]
- body: rfdistal
  point: [0.077139, 0.011, 0.041286]
  normal: [0.122409, 0.0, -0.99248]
- body: lfknuckle
  point: [0.081513, 0.038304, 0.011462]
  normal: [-0.168059, -0.0, 0.985777]
- body: thmiddle
  point: [0.068099, -0.064022, 0.036786]
  normal: [0.717394, 0.0, -0.696667]
- body: thdistal
  point: [0.080273, -0.062604, 0.042603]
  normal: [-0.077349, 0.0, -0.997004]
required_groups: [middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.015, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.015, 0.09]
  pos: [0.079, -2.940659428679951e-05, 0.0262]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
