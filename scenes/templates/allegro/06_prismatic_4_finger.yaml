hand: allegro
feix_id: 6
name: Prismatic 4 Finger
generation: 0
q: [0.0, 1.364702, 0.267708, 0.208083, 0.0, 1.503412, 0.109467, 0.0528, 0.0, 1.37046, 1.45956, 1.37766, 1.308734, 0.683882,
  0.81697, -0.074734]
contacts:
- body: ff_distal
  point: [0.004324, -0.044802, 0.115443]
  normal: [-0.96383, 0.018607, -0.265867]
- body: mf_distal
  point: [0.004686, 0.000141, 0.117264]
  normal: [-0.999544, 0.009102, -0.028801]
- body: th_distal
  point: [-0.00836, -0.008447, 0.114552]
  normal: [0.999544, -0.009102, 0.028801]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (box [0.012, 0.06, 0.006], pad:index,middle,ring)
reference_object:
  kind: box
  size: [0.012, 0.06, 0.006]
  pos: [-0.0011834874688731534, -0.0021949130870490842, 0.1049683073626108]
  quat: [0.6966286351219155, 0.011538027600521427, -0.7171243023088785, -0.017554306744242576]
