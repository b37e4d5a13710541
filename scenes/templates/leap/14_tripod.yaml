hand: leap
feix_id: 14
name: Tripod
generation: 0
q: [0.469937, 0.0, 0.221693, 0.134724, 0.435005, 0.0, 0.324529, 0.441355, 1.178503, 0.0, 0.988753, 1.075103, 1.697272, 0.092118,
  1.770224, -1.147895]
contacts:
- body: if_px
  point: [0.020223, 0.0047, 0.043518]
  normal: [-0.385342, 0.525215, 0.758723]
- body: mf_px
  point: [0.020195, 0.0241, 0.04219]
  normal: [-0.376257, -0.450379, 0.809685]
- body: th_ds
  point: [-0.003468, 0.015025, 0.070162]
  normal: [0.80903, 0.001077, -0.587767]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.01990066719055176], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.01990066719055176]
  pos: [0.012631837626923409, 0.015046789740772453, 0.05846499858380157]
  quat: [1.0, 0.0, 0.0, 0.0]
