hand: leap
feix_id: 2
name: Small Diameter
generation: 0
q: [0.48167, 0.0, 1.797734, 1.294155, 0.476362, 0.0, 1.797734, 1.294206, 0.476893, 0.0, 1.797734, 1.293932, 0.499544, 0.251118,
  1.029002, 0.905505]
contacts:
- body: palm
  point: [-0.009, 0.037, 0.028]
  normal: [0.152823, -0.0, 0.988254]
- body: if_ds
  point: [-0.011712, -0.0076, 0.04644]
  normal: [0.434116, 0.0, -0.900857]
- body: mf_ds
  point: [-0.011663, 0.0378, 0.046463]
  normal: [0.429112, 0.0, -0.903251]
- body: rf_ds
  point: [-0.011668, 0.0832, 0.04646]
  normal: [0.429633, 0.0, -0.903004]
- body: th_ds
  point: [-0.008466, -0.026355, 0.047364]
  normal: [0.099495, 0.0, -0.995038]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0095, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0095, 0.09]
  pos: [-0.0075, 0.0224, 0.037700000000000004]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
