hand: leap
feix_id: 30
name: Palmar
generation: 0
q: [0.302388, 0.0, 1.797734, 0.82325, 0.302388, 0.0, 1.797734, 0.82325, 0.302388, 0.0, 1.797734, 0.824526, 0.87933, 0.163557,
  0.648977, 1.258942]
contacts:
- body: palm
  point: [-0.0312, 0.02779, 0.0345]
  normal: [0.0, 0.0, 1.0]
- body: if_ds
  point: [0.009603, -0.007601, 0.0589]
  normal: [0.0, 0.0, -1.0]
- body: mf_ds
  point: [0.009503, 0.037799, 0.0589]
  normal: [0.0, 0.0, -1.0]
- body: rf_ds
  point: [0.009514, 0.082414, 0.058899]
  normal: [0.0, -0.071375, -0.99745]
- body: th_ds
  point: [-0.009867, -0.022866, 0.058896]
  normal: [0.0, 0.0, -1.0]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [-0.017999999999999995, 0.0224, 0.046700000000000005]
  quat: [1.0, 0.0, 0.0, 0.0]
