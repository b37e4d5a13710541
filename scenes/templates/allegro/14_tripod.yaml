hand: allegro
feix_id: 14
name: Tripod
generation: 0
q: [0.0, 1.090706, 0.461391, 0.398146, 0.0, 1.522734, 0.693985, -0.139734, 0.0, 0.837503, 0.891953, 0.841903, 1.308734, 0.388976,
  0.724595, -0.074734]
contacts:
- body: ff_distal
  point: [0.026583, -0.032158, 0.097521]
  normal: [-0.891206, 0.393653, 0.225363]
- body: mf_medial
  point: [0.004406, -0.01375, 0.090501]
  normal: [0.321328, -0.660298, 0.678789]
- body: mf_distal
  point: [0.000962, -0.01375, 0.09691]
  normal: [0.59052, -0.737644, 0.327364]
- body: th_distal
  point: [-0.007331, -0.027175, 0.109808]
  normal: [0.89739, 0.128995, -0.421962]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.018693434227621337], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.018693434227621337]
  pos: [0.009744575456722693, -0.024720621032589263, 0.10177857489969029]
  quat: [1.0, 0.0, 0.0, 0.0]
