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
  point: [-0.016513, -0.042924, 0.121198]
  normal: [0.97439, 0.165828, 0.151871]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (capsule [0.0026115128833475564, 0.06], pad:index)
reference_object:
  kind: capsule
  size: [0.0026115128833475564, 0.06]
  pos: [-0.012146567720078378, -0.04257220769619062, 0.11203334634602663]
  quat: [0.9969005174464799, -0.006856852210607339, -0.07837309418864749, 0.0]
