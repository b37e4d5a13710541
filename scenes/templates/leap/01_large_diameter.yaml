hand: leap
feix_id: 1
name: Large Diameter
generation: 0
q: [1.214869, 0.0, 0.267221, 0.945329, 1.212768, 0.0, 0.269445, 0.944173, 1.212978, 0.0, 0.269222, 0.943985, -0.261734, 1.795249,
  1.85068, -0.139144]
contacts:
- body: palm
  point: [-0.043, -0.025, 0.0345]
  normal: [0.0, -0.0, 1.0]
- body: if_px
  point: [-0.000633, 0.0047, 0.06395]
  normal: [-0.937324, -0.0, 0.34846]
- body: if_md
  point: [0.002033, 0.0092, 0.083581]
  normal: [-0.996307, 0.0, -0.085867]
- body: if_ds
  point: [-0.013394, -0.0076, 0.113855]
  normal: [-0.654989, 0.0, -0.755638]
- body: mf_px
  point: [-0.000666, 0.0501, 0.063861]
  normal: [-0.93659, -0.0, 0.350428]
- body: mf_md
  point: [0.002036, 0.0546, 0.083543]
  normal: [-0.99638, 0.0, -0.085015]
- body: mf_ds
  point: [-0.013359, 0.0378, 0.113824]
  normal: [-0.655769, 0.0, -0.754962]
- body: rf_px
  point: [-0.000663, 0.0955, 0.06387]
  normal: [-0.936663, -0.0, 0.350231]
- body: rf_md
  point: [0.002036, 0.1, 0.083547]
  normal: [-0.996372, 0.0, -0.085101]
- body: rf_ds
  point: [-0.013352, 0.0832, 0.113818]
  normal: [-0.655921, 0.0, -0.75483]
- body: th_px
  point: [-0.073633, -0.019141, 0.048945]
  normal: [0.705702, -0.0, 0.708509]
- body: th_ds
  point: [-0.082365, -0.019595, 0.070745]
  normal: [0.975086, -0.0, 0.221826]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.045, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.045, 0.09]
  pos: [-0.043, 0.0224, 0.0797]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
