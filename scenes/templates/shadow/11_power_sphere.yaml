hand: shadow
feix_id: 11
name: Power Sphere
generation: 0
q: [0.0, 0.0, 0.0, 1.483534, 0.598211, 0.598211, 0.0, 1.483534, 0.259732, 0.259732, 0.0, 1.416028, 0.18507, 0.18507, 0.087266,
  0.0, 1.392915, 0.167158, 0.167158, -0.323204, 1.134434, 0.122134, 0.610834, 1.150702]
contacts:
- body: palm
  point: [0.058, -2.9e-05, 0.011]
  normal: [0.0, 0.0, 1.0]
- body: ffdistal
  point: [0.068888, -0.02673, 0.069085]
  normal: [-0.300762, 0.737597, -0.60456]
- body: mfproximal
  point: [0.094076, -0.008866, 0.044044]
  normal: [-0.967797, 0.237065, 0.084668]
- body: mfmiddle
  point: [0.092597, -0.008816, 0.053227]
  normal: [-0.955706, 0.242712, -0.166484]
- body: rfproximal
  point: [0.092686, 0.008804, 0.041788]
  normal: [-0.95818, -0.244013, 0.149492]
- body: rfmiddle
  point: [0.09309, 0.008804, 0.048264]
  normal: [-0.969327, -0.244013, -0.029381]
- body: lfproximal
  point: [0.085063, 0.023947, 0.045422]
  normal: [-0.747601, -0.662329, 0.04911]
- body: lfmiddle
  point: [0.085265, 0.023622, 0.049969]
  normal: [-0.753182, -0.653349, -0.076492]
- body: thdistal
  point: [0.05738, -0.030564, 0.067969]
  normal: [0.016794, 0.826745, -0.562326]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (sphere [0.036], palm)
reference_object:
  kind: sphere
  size: [0.036]
  pos: [0.058, -2.940659428679951e-05, 0.04719999999999999]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
