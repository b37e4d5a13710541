hand: shadow
feix_id: 2
name: Small Diameter
generation: 0
q: [0.0, 0.0, 0.0, 1.103435, 1.483534, 1.483534, 0.0, 1.348908, 1.425879, 1.425879, 0.0, 1.103435, 1.483534, 1.483534, 0.087266,
  0.0, 0.0, 0.087266, 0.087266, 0.104535, 0.493662, -0.013229, 0.170674, 1.306477]
contacts:
- body: palm
  point: [0.08225, -0.01, 0.011]
  normal: [0.22596, -0.0, 0.974137]
- body: ffproximal
  point: [0.092822, -0.033, 0.015661]
  normal: [-0.855396, -0.0, 0.517974]
- body: ffdistal
  point: [0.08446, -0.033, 0.03051]
  normal: [0.004036, 0.0, -0.999992]
- body: mfproximal
  point: [0.093962, -0.011, 0.018564]
  normal: [-0.97545, -0.0, 0.22022]
- body: mfdistal
  point: [0.079049, -0.011, 0.028985]
  normal: [0.549628, 0.0, -0.83541]
- body: rfproximal
  point: [0.092822, 0.011, 0.015661]
  normal: [-0.855396, -0.0, 0.517974]
- body: rfdistal
  point: [0.08446, 0.011, 0.03051]
  normal: [0.004036, 0.0, -0.999992]
- body: lfknuckle
  point: [0.084509, 0.038299, 0.011612]
  normal: [-0.000975, -0.0, 1.0]
- body: lfproximal
  point: [0.087556, 0.032286, 0.01165]
  normal: [-0.319917, -0.0, 0.947446]
- body: thmiddle
  point: [0.07802, -0.067319, 0.029167]
  normal: [0.60777, 0.0, -0.794113]
- body: thdistal
  point: [0.085161, -0.06526, 0.030367]
  normal: [-0.068216, 0.0, -0.997671]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0095, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0095, 0.09]
  pos: [0.08449999999999999, -2.940659428679951e-05, 0.0207]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
