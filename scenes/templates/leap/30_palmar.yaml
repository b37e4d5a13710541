hand: leap
feix_id: 30
name: Palmar
generation: 0
q: [0.747664, 0.0, 1.797734, 0.748365, 0.741956, 0.0, 1.797734, 0.752754, 0.742527, 0.0, 1.797734, 0.752927, 1.04282, 0.086032,
  0.385547, 1.66605]
contacts:
- body: palm
  point: [-0.06, 0.045563, 0.0345]
  normal: [0.0, 0.0, 1.0]
- body: if_ds
  point: [-0.03604, -0.0076, 0.0589]
  normal: [0.0, 0.0, -1.0]
- body: mf_ds
  point: [-0.035822, 0.0378, 0.0589]
  normal: [0.0, 0.0, -1.0]
- body: rf_ds
  point: [-0.035832, 0.082414, 0.058899]
  normal: [0.0, -0.071383, -0.997449]
- body: th_px
  point: [-0.06316, -0.033093, 0.058773]
  normal: [1.0, 0.0, 0.0]
- body: th_ds
  point: [-0.022465, -0.02042, 0.058512]
  normal: [0.0, 0.0, -1.0]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [-0.033, 0.0224, 0.046700000000000005]
  quat: [1.0, 0.0, 0.0, 0.0]
