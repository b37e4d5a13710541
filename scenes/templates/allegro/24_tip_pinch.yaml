hand: allegro
feix_id: 24
name: Tip Pinch
generation: 0
q: [0.0, 1.522734, 0.26189, -0.139734, 0.0, 0.837503, 0.891953, 0.841903, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.178903,
  0.522156, -0.074734]
contacts:
- body: ff_distal
  point: [-0.004429, -0.043247, 0.114509]
  normal: [-0.993461, 0.086918, -0.074026]
- body: th_distal
  point: [-0.020513, -0.043428, 0.116886]
  normal: [0.925196, 0.11081, -0.362951]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (sphere [0.008279235839843751], pad:index)
reference_object:
  kind: sphere
  size: [0.008279235839843751]
  pos: [-0.01285260213509626, -0.04251043683350491, 0.11388127829256839]
  quat: [1.0, 0.0, 0.0, 0.0]
