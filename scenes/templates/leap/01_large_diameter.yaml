hand: leap
feix_id: 1
name: Large Diameter
generation: 0
q: [0.950138, 0.0, 0.558715, 0.715213, 0.947857, 0.0, 0.561265, 0.71239, 0.948085, 0.0, 0.56101, 0.712335, 1.273505, 0.274116,
  -0.285022, 1.039041]
contacts:
- body: palm
  point: [-0.031, -0.025, 0.0345]
  normal: [0.0, -0.0, 1.0]
- body: if_px
  point: [0.00577, 0.0047, 0.053413]
  normal: [-0.813496, -0.0, 0.581571]
- body: if_md
  point: [0.014116, 0.0092, 0.076954]
  normal: [-0.998153, -0.0, 0.060758]
- body: if_ds
  point: [0.004893, -0.0076, 0.107172]
  normal: [-0.794097, 0.0, -0.607791]
- body: mf_px
  point: [0.00571, 0.0501, 0.053329]
  normal: [-0.812167, -0.0, 0.583425]
- body: mf_md
  point: [0.014114, 0.0546, 0.076914]
  normal: [-0.998099, -0.0, 0.06163]
- body: mf_ds
  point: [0.004963, 0.0378, 0.10708]
  normal: [-0.795647, 0.0, -0.605761]
- body: rf_px
  point: [0.005716, 0.0955, 0.053338]
  normal: [-0.8123, -0.0, 0.58324]
- body: rf_md
  point: [0.014114, 0.1, 0.076913]
  normal: [-0.998097, -0.0, 0.061656]
- body: rf_ds
  point: [0.004965, 0.0832, 0.107077]
  normal: [-0.795696, 0.0, -0.605696]
- body: th_px
  point: [-0.074264, -0.02381, 0.06662]
  normal: [0.957208, -0.0, 0.289402]
- body: th_ds
  point: [-0.072207, -0.032027, 0.098253]
  normal: [0.911839, 0.0, -0.410548]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.045, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.045, 0.09]
  pos: [-0.030999999999999996, 0.0224, 0.0797]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
