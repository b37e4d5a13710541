hand: leap
feix_id: 11
name: Power Sphere
generation: 0
q: [1.265599, 0.0, 0.363653, 1.474071, 1.145462, 0.0, 0.645594, 0.942799, 2.142734, 0.0, 1.797734, 1.954734, 0.227793, 1.080037,
  1.144191, 0.855616]
contacts:
- body: palm
  point: [-0.034, 0.0224, 0.0345]
  normal: [0.0, 0.0, 1.0]
- body: if_px
  point: [-0.003882, 0.0047, 0.061211]
  normal: [-0.831998, 0.488954, 0.262113]
- body: if_md
  point: [-0.002608, 0.0092, 0.082978]
  normal: [-0.867178, 0.364645, -0.339172]
- body: if_ds
  point: [-0.032381, -0.000609, 0.0986]
  normal: [-0.044731, 0.635595, -0.770726]
- body: mf_px
  point: [-0.001062, 0.0241, 0.055779]
  normal: [-0.909896, -0.046957, 0.41217]
- body: mf_md
  point: [0.001265, 0.0224, 0.078876]
  normal: [-0.974163, -3.0e-06, -0.225845]
- body: mf_ds
  point: [-0.012459, 0.0228, 0.099791]
  normal: [-0.595051, -0.011045, -0.803612]
- body: th_ds
  point: [-0.040134, -0.00356, 0.09517]
  normal: [0.169467, 0.717161, -0.675989]
required_groups: [index, middle, thumb, palm]
source: scenes/templates/make_templates.py (sphere [0.036], palm)
reference_object:
  kind: sphere
  size: [0.036]
  pos: [-0.033999999999999996, 0.0224, 0.0707]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
