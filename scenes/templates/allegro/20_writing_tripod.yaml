hand: allegro
feix_id: 20
name: Writing Tripod
generation: 0
q: [0.0, 1.522734, 0.345304, -0.139734, 0.0, 1.37046, 1.45956, 1.37766, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.158964,
  0.562234, -0.074734]
contacts:
- body: ff_distal
  point: [-0.008599, -0.042883, 0.107536]
  normal: [-0.983863, 0.086078, -0.156857]
- body: th_distal
  point: [-0.016821, -0.041131, 0.119659]
  normal: [0.915595, -0.373064, 0.150029]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (capsule [0.002769008636474609, 0.06], pad:index)
reference_object:
  kind: capsule
  size: [0.002769008636474609, 0.06]
  pos: [-0.01230152196151743, -0.042558650768982964, 0.11200864199341841]
  quat: [0.9969005174464799, -0.006856852210607339, -0.07837309418864749, 0.0]
