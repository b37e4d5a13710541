hand: allegro
feix_id: 15
name: Fixed Hook
generation: 0
q: [0.0, 0.178427, 0.0, 1.530734, 0.0, 0.191335, 0.269743, 1.530734, 0.0, 0.178427, 0.0, 1.530734, 0.350266, 0.0, 0.0, 0.0]
contacts:
- body: ff_proximal
  point: [0.064805, -0.063107, 0.019228]
  normal: [-0.147877, -0.0, 0.989006]
- body: ff_medial
  point: [0.065173, -0.063139, 0.019295]
  normal: [-0.178139, -0.0, 0.984005]
- body: mf_proximal
  point: [0.06532, 0.01375, 0.019323]
  normal: [-0.19017, -0.0, 0.981751]
- body: mf_medial
  point: [0.068428, 0.01375, 0.020374]
  normal: [-0.444914, -0.0, 0.895573]
- body: rf_proximal
  point: [0.064805, 0.063107, 0.019228]
  normal: [-0.147877, -0.0, 0.989006]
- body: rf_medial
  point: [0.065173, 0.063139, 0.019295]
  normal: [-0.178139, -0.0, 0.984005]
required_groups: [index, middle, ring]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.063, 0.0, 0.0313]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
