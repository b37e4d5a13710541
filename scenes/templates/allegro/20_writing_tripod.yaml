hand: allegro
feix_id: 20
name: Writing Tripod
generation: 0
q: [0.0, 1.522734, 0.345304, -0.139734, 0.0, 1.37046, 1.45956, 1.37766, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.158964,
  0.562234, -0.074734]
contacts:
- body: ff_distal
  point: [-0.010162, -0.042746, 0.117412]
  normal: [-0.983863, 0.086078, -0.156857]
- body: th_distal
  point: [-0.016509, -0.042949, 0.121199]
  normal: [0.974736, 0.163704, 0.151956]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (capsule [0.002481944057896608, 0.06], pad:index)
reference_object:
  kind: capsule
  size: [0.002481944057896608, 0.06]
  pos: [-0.012019089749001252, -0.042583360727940014, 0.11205367015722421]
  quat: [0.9969005174464799, -0.006856852210607339, -0.07837309418864749, 0.0]
