hand: allegro
feix_id: 14
name: Tripod
generation: 0
q: [0.0, 1.090823, 0.461809, 0.398557, 0.0, 1.157462, 0.527512, -0.106214, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.388976,
  0.724595, -0.074734]
contacts:
- body: ff_distal
  point: [0.026546, -0.032155, 0.09751]
  normal: [-0.887001, 0.402043, 0.227134]
- body: mf_distal
  point: [0.024502, -0.01375, 0.101815]
  normal: [-0.793404, -0.608663, -0.006318]
- body: th_distal
  point: [-0.00731, -0.027202, 0.109846]
  normal: [0.899197, 0.126748, -0.418783]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.01825080791866987], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.01825080791866987]
  pos: [0.010179971437187532, -0.0247368589745917, 0.10170057029206621]
  quat: [1.0, 0.0, 0.0, 0.0]
