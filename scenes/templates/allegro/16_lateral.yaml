hand: allegro
feix_id: 16
name: Lateral
generation: 0
q: [0.0, 1.522734, 1.3877, 0.68883, 0.0, 0.837503, 0.891953, 0.841903, 0.0, 0.837503, 0.891953, 0.841903, 0.350266, 0.636137,
  1.441175, -0.074734]
contacts:
- body: ff_proximal
  point: [0.006316, -0.05799, 0.052016]
  normal: [-0.087157, -0.996195, 0.0]
- body: ff_medial
  point: [-0.002436, -0.057224, 0.058336]
  normal: [-0.087157, -0.996195, 0.0]
- body: th_distal
  point: [-0.006405, -0.058843, 0.059295]
  normal: [0.087157, 0.996195, 0.0]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (box [0.01, 0.001, 0.01], side:index)
reference_object:
  kind: box
  size: [0.01, 0.001, 0.01]
  pos: [-0.002541072587712125, -0.05841969941398064, 0.05833648293209314]
  quat: [0.04332895938719345, 0.1152128285182194, -0.005030370116409968, 0.9923826383002406]
