hand: shadow
feix_id: 27
name: Quadpod
generation: 0
q: [0.0, 0.0, 0.0, 0.217153, 0.660599, 0.660599, 0.0, 0.086395, 0.209205, 0.209205, 0.0, 0.217153, 0.660599, 0.660599, 0.087266,
  0.0, 1.33518, 1.33518, 1.33518, 0.959934, 1.134434, 0.097274, -0.187261, -0.174533]
contacts:
- body: ffmiddle
  point: [0.141961, -0.02787, 0.024904]
  normal: [-0.632108, 0.569975, 0.524945]
- body: ffdistal
  point: [0.148253, -0.028187, 0.03963]
  normal: [-0.823774, 0.566287, 0.026737]
- body: mfproximal
  point: [0.125771, -0.011, 0.011352]
  normal: [-0.086288, -0.0, 0.99627]
- body: rfmiddle
  point: [0.141961, 0.00587, 0.024904]
  normal: [-0.632108, -0.569975, 0.524945]
- body: rfdistal
  point: [0.148253, 0.006187, 0.03963]
  normal: [-0.823774, -0.566287, 0.026737]
- body: thdistal
  point: [0.100062, -0.014407, 0.058186]
  normal: [0.788825, 0.115904, -0.60359]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.029398193359374998], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029398193359374998]
  pos: [0.12325194672862874, -0.011000000000000001, 0.040441670830493145]
  quat: [1.0, 0.0, 0.0, 0.0]
