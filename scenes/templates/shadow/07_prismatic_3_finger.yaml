hand: shadow
feix_id: 7
name: Prismatic 3 Finger
generation: 0
q: [0.0, 0.0, 0.0, 0.879895, 0.474607, 0.474607, 0.0, 0.705859, 0.751605, 0.751605, 0.0, 0.879897, 0.474604, 0.474604, 0.087266,
  0.0, 1.186827, 1.186827, 1.186827, 0.959934, 1.134434, 0.122134, -0.247368, -0.174534]
contacts:
- body: ffdistal
  point: [0.117349, -0.033, 0.070075]
  normal: [-0.994353, 0.0, 0.106126]
- body: mfdistal
  point: [0.116942, -0.011, 0.069733]
  normal: [-0.989198, 0.0, 0.146586]
- body: rfdistal
  point: [0.117349, 0.011, 0.070075]
  normal: [-0.994353, 0.0, 0.106126]
- body: thdistal
  point: [0.100233, -0.015131, 0.065357]
  normal: [0.994353, 0.0, -0.106126]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (box [0.012, 0.03, 0.008147361755371094], pad:index,middle,ring)
reference_object:
  kind: box
  size: [0.012, 0.03, 0.008147361755371094]
  pos: [0.10778880860178083, -0.011000000000000001, 0.05892482756410598]
  quat: [0.74368201338546, -0.0, -0.6685335167117267, 0.0]
