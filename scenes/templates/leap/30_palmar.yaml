hand: leap
feix_id: 30
name: Palmar
generation: 0
q: [0.302388, 0.0, 1.797734, 0.82325, 0.302388, 0.0, 1.797734, 0.82325, 0.302388, 0.0, 1.797734, 0.824526, 0.87933, 0.163557,
  0.648977, 1.258942]
contacts:
- body: palm
  point: [-0.03, 0.0185, 0.0345]
  normal: [0.0, 0.0, 1.0]
- body: if_ds
  point: [0.011513, -0.007601, 0.059067]
  normal: [0.0, 0.0, -1.0]
- body: mf_ds
  point: [0.011413, 0.037799, 0.059067]
  normal: [0.0, 0.0, -1.0]
- body: rf_ds
  point: [0.011437, 0.083199, 0.059041]
  normal: [0.0, 0.0, -1.0]
- body: th_ds
  point: [-0.011139, -0.02442, 0.05908]
  normal: [0.0, 0.0, -1.0]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (box [0.03, 0.06, 0.012], palm)
reference_object:
  kind: box
  size: [0.03, 0.06, 0.012]
  pos: [-0.017999999999999995, 0.0224, 0.046700000000000005]
  quat: [1.0, 0.0, 0.0, 0.0]
