hand: shadow
feix_id: 28
name: Sphere 3 Finger
generation: 0
q: [0.0, 0.0, 0.0, 0.783114, 0.507202, 0.507202, 0.0, 0.832826, 0.536451, 0.536451, 0.261834, 0.0, 0.087266, 0.087266, 0.087266,
  0.261834, 0.0, 0.087266, 0.087266, 0.147382, 1.019469, -0.122122, 0.205798, 0.359729]
contacts:
- body: ffproximal
  point: [0.114106, -0.030022, 0.031002]
  normal: [-0.665751, 0.330882, 0.668799]
- body: ffmiddle
  point: [0.121385, -0.030022, 0.043311]
  normal: [-0.906796, 0.330882, 0.261224]
- body: mfproximal
  point: [0.115742, -0.013073, 0.031428]
  normal: [-0.719941, -0.230342, 0.654696]
- body: mfmiddle
  point: [0.122793, -0.013073, 0.045318]
  normal: [-0.953418, -0.230342, 0.194776]
- body: thdistal
  point: [0.084093, -0.043001, 0.068116]
  normal: [0.328064, 0.760669, -0.56014]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.03], palm)
reference_object:
  kind: sphere
  size: [0.03]
  pos: [0.094, -0.0200294065942868, 0.051199999999999996]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
