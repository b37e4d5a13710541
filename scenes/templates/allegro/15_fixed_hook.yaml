hand: allegro
feix_id: 15
name: Fixed Hook
generation: 0
q: [0.0, 0.178427, 0.0, 1.530734, 0.0, 0.191335, 0.269743, 1.530734, 0.0, 0.178427, 0.0, 1.530734, 0.350266, 0.0, 0.0, 0.0]
contacts:
- body: ff_proximal
  point: [0.065704, -0.052834, 0.019228]
  normal: [-0.218562, -0.0, 0.975823]
- body: ff_medial
  point: [0.065704, -0.052834, 0.019228]
  normal: [-0.218562, -0.0, 0.975823]
- body: mf_proximal
  point: [0.068251, 0.0, 0.01989]
  normal: [-0.418067, -0.0, 0.908416]
- body: mf_medial
  point: [0.065754, 0.0, 0.019046]
  normal: [-0.219301, -0.0, 0.975657]
- body: rf_proximal
  point: [0.065704, 0.052834, 0.019228]
  normal: [-0.218562, -0.0, 0.975823]
- body: rf_medial
  point: [0.065704, 0.052834, 0.019228]
  normal: [-0.218562, -0.0, 0.975823]
required_groups: [index, middle, ring]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.063, 0.0, 0.0313]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
