hand: shadow
feix_id: 11
name: Power Sphere
generation: 0
q: [0.0, 0.0, 0.0, 1.013106, 0.545961, 0.545961, 0.0, 0.668973, 0.776268, 0.776268, 0.0, 0.553423, 0.807882, 0.807882, 0.087266,
  0.0, 0.657555, 0.746807, 0.746807, 0.001766, 1.074128, 0.122134, 0.610834, 0.334977]
contacts:
- body: palm
  point: [0.088, -2.9e-05, 0.011]
  normal: [0.0, 0.0, 1.0]
- body: ffproximal
  point: [0.10901, -0.026435, 0.034095]
  normal: [-0.5804, 0.729438, 0.362017]
- body: ffmiddle
  point: [0.112761, -0.026435, 0.04691]
  normal: [-0.684, 0.729438, 0.008023]
- body: mfproximal
  point: [0.109779, -0.008816, 0.019652]
  normal: [-0.601637, 0.242712, 0.761002]
- body: mfdistal
  point: [0.119201, -0.008914, 0.063262]
  normal: [-0.861917, 0.245427, -0.443693]
- body: rfproximal
  point: [0.106452, 0.008804, 0.017334]
  normal: [-0.509714, -0.244013, 0.825014]
- body: rfdistal
  point: [0.120671, 0.008903, 0.059978]
  normal: [-0.902512, -0.246743, -0.352973]
- body: lfproximal
  point: [0.105696, 0.025205, 0.028213]
  normal: [-0.488853, -0.697082, 0.524499]
- body: lfmiddle
  point: [0.115367, 0.024003, 0.045706]
  normal: [-0.750771, -0.65929, 0.040976]
- body: lfdistal
  point: [0.109814, 0.022858, 0.064828]
  normal: [-0.602593, -0.632256, -0.486964]
- body: thdistal
  point: [0.077747, -0.025919, 0.07033]
  normal: [0.283242, 0.715199, -0.638956]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (sphere [0.036], palm)
reference_object:
  kind: sphere
  size: [0.036]
  pos: [0.088, -2.940659428679951e-05, 0.04719999999999999]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
