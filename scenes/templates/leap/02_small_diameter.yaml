hand: leap
feix_id: 2
name: Small Diameter
generation: 0
q: [0.859136, 0.0, 1.797734, 0.405116, 0.855287, 0.0, 1.797734, 0.409112, 0.855672, 0.0, 1.797734, 0.408165, 0.445165, 0.551201,
  0.947806, 0.878749]
contacts:
- body: palm
  point: [-0.02, -0.025, 0.0345]
  normal: [0.347314, -0.0, 0.937749]
- body: if_md
  point: [-0.005908, 0.0052, 0.066066]
  normal: [-0.465958, 0.0, -0.884807]
- body: if_ds
  point: [-0.012712, 0.0074, 0.066849]
  normal: [-0.079517, 0.0, -0.996834]
- body: mf_md
  point: [-0.005833, 0.0506, 0.066065]
  normal: [-0.46936, 0.0, -0.883007]
- body: mf_ds
  point: [-0.012714, 0.0528, 0.066849]
  normal: [-0.079371, 0.0, -0.996845]
- body: rf_md
  point: [-0.00584, 0.096, 0.066065]
  normal: [-0.46902, 0.0, -0.883187]
- body: rf_ds
  point: [-0.012705, 0.0982, 0.066848]
  normal: [-0.079931, 0.0, -0.9968]
- body: th_ds
  point: [-0.020301, -0.029057, 0.065607]
  normal: [0.389321, 0.0, -0.921102]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.016, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.016, 0.09]
  pos: [-0.013999999999999999, 0.0224, 0.0507]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
