hand: leap
feix_id: 27
name: Quadpod
generation: 0
q: [0.778379, 0.0, 0.607537, 0.485536, 1.230653, 0.0, 0.818866, 0.644585, 0.751897, 0.0, 0.630477, 0.762521, 1.942456, 0.133994,
  1.382685, -1.044873]
contacts:
- body: if_md
  point: [0.023728, 0.0092, 0.076084]
  normal: [-0.281498, 0.956492, 0.076692]
- body: mf_px
  point: [0.014932, 0.037799, 0.077307]
  normal: [0.333623, -2.0e-06, 0.942707]
- body: mf_md
  point: [0.011529, 0.037799, 0.085663]
  normal: [0.460651, -2.0e-06, -0.887581]
- body: rf_md
  point: [0.024696, 0.066, 0.075107]
  normal: [-0.313888, -0.943142, 0.109353]
- body: th_ds
  point: [-0.012832, 0.037874, 0.089055]
  normal: [0.934958, -0.002483, -0.354751]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.02970049147374898], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.02970049147374898]
  pos: [0.01531070882069004, 0.037799269959940526, 0.07837688612735226]
  quat: [1.0, 0.0, 0.0, 0.0]
