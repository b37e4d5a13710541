hand: leap
feix_id: 2
name: Small Diameter
generation: 0
q: [0.859136, 0.0, 1.797734, 0.405116, 0.855287, 0.0, 1.797734, 0.409112, 0.855672, 0.0, 1.797734, 0.408165, 0.445165, 0.551201,
  0.947806, 0.878749]
contacts:
- body: palm
  point: [-0.02, 0.033, 0.0345]
  normal: [0.347314, -0.0, 0.937749]
- body: if_md
  point: [-0.005888, -0.0078, 0.066055]
  normal: [-0.467109, 0.0, -0.8842]
- body: if_ds
  point: [-0.012641, -0.0076, 0.066843]
  normal: [-0.083887, 0.0, -0.996475]
- body: mf_md
  point: [-0.005806, 0.0376, 0.066051]
  normal: [-0.470909, 0.0, -0.882182]
- body: mf_ds
  point: [-0.012518, 0.0378, 0.066833]
  normal: [-0.091466, 0.0, -0.995808]
- body: rf_md
  point: [-0.005814, 0.083, 0.066051]
  normal: [-0.47053, 0.0, -0.882384]
- body: rf_ds
  point: [-0.012527, 0.0832, 0.066834]
  normal: [-0.090937, 0.0, -0.995857]
- body: th_ds
  point: [-0.020698, -0.028019, 0.065501]
  normal: [0.412307, 0.0, -0.911045]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.016, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.016, 0.09]
  pos: [-0.013999999999999999, 0.0224, 0.0507]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
