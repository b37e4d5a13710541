hand: allegro
feix_id: 27
name: Quadpod
generation: 0
q: [0.0, 0.722631, 0.782344, 0.721819, 0.0, 0.772038, 0.612718, 0.44041, 0.0, 1.37046, 1.45956, 1.37766, 1.308734, 0.306599,
  0.928867, -0.074734]
contacts:
- body: ff_distal
  point: [0.041401, -0.033455, 0.080732]
  normal: [-0.64725, 0.685479, -0.333445]
- body: mf_medial
  point: [0.051024, -0.01299, 0.065329]
  normal: [-0.982744, -0.0, 0.184969]
- body: mf_distal
  point: [0.049823, -0.003641, 0.080379]
  normal: [-0.900462, -0.303416, -0.311619]
- body: th_distal
  point: [0.002267, -0.022988, 0.091169]
  normal: [0.657343, 0.331753, -0.676639]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.02965457316234512], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.02965457316234512]
  pos: [0.022077895988181585, -0.012989891589891778, 0.07077697470579829]
  quat: [1.0, 0.0, 0.0, 0.0]
