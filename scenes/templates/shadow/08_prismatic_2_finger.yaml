hand: shadow
feix_id: 8
name: Prismatic 2 Finger
generation: 0
q: [0.0, 0.0, 0.0, 1.114048, 0.357082, 0.357082, 0.0, 1.056216, 0.492031, 0.492031, 0.0, 1.186827, 1.186827, 1.186827, 0.087266,
  0.0, 1.186827, 1.186827, 1.186827, 0.959934, 1.134434, 0.067652, -0.610834, -0.174534]
contacts:
- body: ffmiddle
  point: [0.10813, -0.033, 0.063671]
  normal: [-0.986261, 0.0, -0.165193]
- body: ffdistal
  point: [0.104812, -0.033, 0.079442]
  normal: [-0.986261, 0.0, -0.165193]
- body: mfdistal
  point: [0.105093, -0.011, 0.079567]
  normal: [-0.986261, 0.0, -0.165193]
- body: thdistal
  point: [0.088235, -0.027346, 0.076154]
  normal: [0.986261, 0.0, 0.165193]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (box [0.012, 0.02, 0.008466591835021972], pad:index,middle)
reference_object:
  kind: box
  size: [0.012, 0.02, 0.008466591835021972]
  pos: [0.0974161146530179, -0.022, 0.07273089864700277]
  quat: [0.6460676228527829, 0.0, -0.7632801757555049, 0.0]
