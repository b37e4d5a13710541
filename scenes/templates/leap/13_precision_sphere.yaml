hand: leap
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.649454, -0.15, 0.55949, 0.683177, 1.040062, 0.0, 0.748236, 0.585533, 1.92846, 0.15, 1.61796, 1.75926, 1.775211, 0.183047,
  1.325175, -0.984076]
contacts:
- body: if_md
  point: [0.033709, 0.005273, 0.073254]
  normal: [-0.470785, 0.827218, 0.306712]
- body: mf_px
  point: [0.016134, 0.033316, 0.077649]
  normal: [0.259754, -3.0e-06, 0.965675]
- body: mf_md
  point: [0.017878, 0.033316, 0.083067]
  normal: [-0.215797, 2.0e-06, 0.976438]
- body: mf_ds
  point: [0.003288, 0.033316, 0.097611]
  normal: [0.719471, 0.0, -0.694522]
- body: th_ds
  point: [-0.013846, 0.029886, 0.096013]
  normal: [0.926543, 0.100574, -0.362495]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.03370042698182135], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.03370042698182135]
  pos: [0.017749074263513687, 0.03331578773123399, 0.0836514381828204]
  quat: [1.0, 0.0, 0.0, 0.0]
