hand: leap
feix_id: 27
name: Quadpod
generation: 0
q: [0.810984, 0.3, 0.564105, 0.510264, 0.759915, 0.0, 0.536972, 0.471282, 0.794969, -0.3, 0.58033, 0.521394, 2.003186, -0.071107,
  1.114202, -1.252734]
contacts:
- body: if_ds
  point: [0.014602, 0.018377, 0.123522]
  normal: [-0.683209, 0.656435, -0.319872]
- body: mf_ds
  point: [0.023552, 0.03789, 0.119796]
  normal: [-0.980551, 0.008177, -0.196093]
- body: rf_ds
  point: [0.014959, 0.057613, 0.123323]
  normal: [-0.695085, -0.647086, -0.313267]
- body: th_ds
  point: [-0.035501, 0.038318, 0.109263]
  normal: [0.987914, -0.006079, 0.154883]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.029900132179260252], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029900132179260252]
  pos: [-0.005962686810454563, 0.038135763367446604, 0.11389361651211805]
  quat: [1.0, 0.0, 0.0, 0.0]
