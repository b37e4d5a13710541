hand: leap
feix_id: 17
name: Index Finger Extension
generation: 0
q: [0.214273, 0.0, 0.179773, 0.195473, 0.833962, 0.0, 1.797734, 0.578536, 0.834351, 0.0, 1.797734, 0.577989, 0.704379, 0.392727,
  0.805312, 1.085575]
contacts:
- body: mf_ds
  point: [-0.014586, 0.0378, 0.065235]
  normal: [0.101535, 0.0, -0.994832]
- body: rf_ds
  point: [-0.014591, 0.0832, 0.065234]
  normal: [0.101888, 0.0, -0.994796]
- body: th_ds
  point: [-0.014877, -0.019002, 0.064798]
  normal: [0.123375, 0.0, -0.99236]
required_groups: [middle, ring, thumb]
source: scenes/templates/make_templates.py (capsule [0.015, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.015, 0.09]
  pos: [-0.012999999999999998, 0.0224, 0.0497]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
