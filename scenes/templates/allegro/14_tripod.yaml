hand: allegro
feix_id: 14
name: Tripod
generation: 0
q: [0.0, 1.090662, 0.461235, 0.397993, 0.0, 1.156017, 0.526854, -0.106082, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.388976,
  0.724595, -0.074734]
contacts:
- body: ff_distal
  point: [0.026596, -0.032159, 0.097525]
  normal: [-0.892757, 0.390502, 0.224707]
- body: mf_distal
  point: [0.024681, -0.01375, 0.101899]
  normal: [-0.809265, -0.587424, -0.00485]
- body: th_distal
  point: [-0.00734, -0.027165, 0.109793]
  normal: [0.896671, 0.129882, -0.423216]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.01886508369445801], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.01886508369445801]
  pos: [0.00957572989468039, -0.024714323995944865, 0.10180882490751562]
  quat: [1.0, 0.0, 0.0, 0.0]
