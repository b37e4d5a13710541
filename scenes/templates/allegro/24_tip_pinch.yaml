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
  point: [-0.020469, -0.043474, 0.116984]
  normal: [0.928808, 0.106986, -0.354781]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (sphere [0.007852192248498199], pad:index)
reference_object:
  kind: sphere
  size: [0.007852192248498199]
  pos: [-0.012428350827280176, -0.04254755452737635, 0.11391289052955528]
  quat: [1.0, 0.0, 0.0, 0.0]
