hand: shadow
feix_id: 5
name: Light Tool
generation: 0
q: [0.0, 0.0, 0.0, 1.483534, 1.198122, 1.198122, 0.0, 1.483534, 1.228392, 1.228392, 0.0, 0.719146, 1.4648, 1.4648, 0.087266,
  0.0, 0.0, 0.087266, 0.087266, -0.625873, 1.018194, -0.122134, 0.610833, 1.483533]
contacts:
- body: palm
  point: [0.08225, -0.002, 0.011]
  normal: [-0.081025, 0.040968, 0.99587]
- body: ffdistal
  point: [0.062804, -0.033, 0.035322]
  normal: [0.163104, -0.082468, -0.983156]
- body: mfproximal
  point: [0.093066, -0.0065, 0.021599]
  normal: [-0.885511, 0.44773, 0.124132]
- body: mfdistal
  point: [0.070803, -0.013032, 0.034724]
  normal: [0.300778, -0.152079, -0.941491]
- body: rfproximal
  point: [0.099054, 0.013329, 0.015104]
  normal: [-0.669687, 0.338606, 0.660958]
- body: rfdistal
  point: [0.096302, 0.012556, 0.033353]
  normal: [-0.510679, 0.258209, -0.820082]
- body: lfknuckle
  point: [0.092021, 0.026316, 0.01113]
  normal: [0.211516, -0.106946, 0.971506]
- body: lfproximal
  point: [0.098963, 0.034562, 0.012765]
  normal: [0.04021, -0.020331, 0.998984]
- body: thproximal
  point: [0.039406, -0.05733, 0.025862]
  normal: [0.871751, -0.440773, -0.213937]
- body: thhub
  point: [0.037317, -0.06535, 0.029571]
  normal: [0.761029, -0.38479, -0.522275]
- body: thmiddle
  point: [0.037404, -0.064484, 0.031516]
  normal: [0.704996, -0.356459, -0.613122]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.082, -2.940659428679951e-05, 0.0232]
  quat: [0.7071067811865476, -0.6310311256350271, 0.31906068150085637, 0.0]
