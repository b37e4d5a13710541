hand: allegro
feix_id: 6
name: Prismatic 4 Finger
generation: 0
q: [0.0, 1.364702, 0.267708, 0.208083, 0.0, 1.503412, 0.109467, 0.0528, 0.0, 1.37046, 1.45956, 1.37766, 1.308734, 0.683882,
  0.81697, -0.074734]
contacts:
- body: ff_distal
  point: [0.004229, -0.044005, 0.115939]
  normal: [-0.96069, 0.084036, -0.264599]
- body: mf_distal
  point: [0.004995, 0.0, 0.114003]
  normal: [-0.999544, 0.009102, -0.028801]
- body: th_distal
  point: [-0.008558, -0.009323, 0.112236]
  normal: [0.999544, -0.009102, 0.028801]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (box [0.012, 0.06, 0.006420096397399903], pad:index,middle,ring)
reference_object:
  kind: box
  size: [0.012, 0.06, 0.006420096397399903]
  pos: [-0.0016033921897349755, -0.0021910894540313254, 0.10495620825781425]
  quat: [0.6966286351219155, 0.011538027600521427, -0.7171243023088785, -0.017554306744242576]
