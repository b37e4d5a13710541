hand: allegro
feix_id: 27
name: Quadpod
generation: 0
q: [0.0, 0.720167, 0.779768, 0.719325, 0.0, 0.771475, 0.612271, 0.440089, 0.0, 1.37046, 1.45956, 1.37766, 1.308734, 0.306599,
  0.928867, -0.074734]
contacts:
- body: ff_distal
  point: [0.041732, -0.033484, 0.080751]
  normal: [-0.658474, 0.678278, -0.326116]
- body: mf_medial
  point: [0.051093, -0.01307, 0.065413]
  normal: [-0.982557, -0.0, 0.185961]
- body: mf_distal
  point: [0.049873, -0.003648, 0.08042]
  normal: [-0.902174, -0.30402, -0.306028]
- body: th_distal
  point: [0.002262, -0.022988, 0.091165]
  normal: [0.657343, 0.331751, -0.67664]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.029896094322204587], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029896094322204587]
  pos: [0.02191446122348069, -0.013069994598983259, 0.07093573570945319]
  quat: [1.0, 0.0, 0.0, 0.0]
