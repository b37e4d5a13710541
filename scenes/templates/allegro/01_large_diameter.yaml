hand: allegro
feix_id: 1
name: Large Diameter
generation: 0
q: [0.0, 1.522734, 0.46697, 0.262518, 0.0, 1.522734, 0.553569, 0.0, 0.0, 1.522734, 0.46697, 0.262518, 0.356618, 1.075734,
  -0.101734, 0.940471]
contacts:
- body: palm
  point: [-0.045, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_medial
  point: [-0.003682, -0.057115, 0.074627]
  normal: [-0.914108, 0.0, -0.40547]
- body: ff_distal
  point: [-0.012465, -0.0433, 0.087677]
  normal: [-0.719796, 0.0, -0.694186]
- body: mf_medial
  point: [-0.005052, 0.01375, 0.07841]
  normal: [-0.874929, 0.0, -0.484251]
- body: mf_distal
  point: [-0.012016, 0.0, 0.087205]
  normal: [-0.729736, 0.0, -0.683729]
- body: rf_medial
  point: [-0.003682, 0.057115, 0.074627]
  normal: [-0.914108, 0.0, -0.40547]
- body: rf_distal
  point: [-0.012465, 0.0433, 0.087677]
  normal: [-0.719796, 0.0, -0.694186]
- body: th_medial
  point: [-0.067046, -0.097591, 0.017732]
  normal: [0.489173, 0.168442, 0.855767]
- body: th_distal
  point: [-0.067553, -0.121783, 0.048719]
  normal: [0.568063, 0.800527, 0.190944]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.045, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.045, 0.09]
  pos: [-0.045, 0.0, 0.056299999999999996]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
