hand: shadow
feix_id: 14
name: Tripod
generation: 0
q: [0.0, 0.0, 0.0, 0.629604, 0.193446, 0.193446, 0.0, 0.557692, 0.692516, 0.692516, 0.0, 0.815943, 0.815943, 0.815943, 0.087266,
  0.0, 0.815943, 0.815943, 0.815943, 0.959934, 1.134434, -0.099734, -0.299009, -0.174534]
contacts:
- body: ffproximal
  point: [0.126785, -0.029596, 0.033452]
  normal: [-0.50965, 0.378245, 0.772779]
- body: ffmiddle
  point: [0.129641, -0.02951, 0.036831]
  normal: [-0.675859, 0.387751, 0.626789]
- body: mfmiddle
  point: [0.134725, -0.014342, 0.042936]
  normal: [-0.881203, -0.371306, 0.292597]
- body: mfdistal
  point: [0.133516, -0.014308, 0.055589]
  normal: [-0.858203, -0.389122, -0.33477]
- body: thdistal
  point: [0.100682, -0.024803, 0.060074]
  normal: [0.810885, 0.143232, -0.567407]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.019568748474121093], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.019568748474121093]
  pos: [0.11655026268689883, -0.022, 0.04897083039617779]
  quat: [1.0, 0.0, 0.0, 0.0]
