hand: shadow
feix_id: 26
name: Sphere 4 Finger
generation: 0
q: [0.0, 0.0, 0.0, 0.979507, 0.087266, 0.087266, 0.0, 0.875155, 0.357134, 0.357134, 0.0, 0.900996, 0.21884, 0.21884, 0.087266,
  0.261834, 0.0, 0.087266, 0.087266, 0.210408, 1.134434, 0.015347, 0.049415, 0.345861]
contacts:
- body: ffproximal
  point: [0.113067, -0.02803, 0.040369]
  normal: [-0.692144, 0.55224, 0.464722]
- body: ffmiddle
  point: [0.114422, -0.028028, 0.042627]
  normal: [-0.729894, 0.552447, 0.402564]
- body: mfproximal
  point: [0.115729, -0.010409, 0.03405]
  normal: [-0.765983, 0.065721, 0.639492]
- body: mfmiddle
  point: [0.122072, -0.010409, 0.045205]
  normal: [-0.941212, 0.065721, 0.331362]
- body: rfproximal
  point: [0.113741, 0.007211, 0.036815]
  normal: [-0.711085, -0.421005, 0.563128]
- body: rfmiddle
  point: [0.117553, 0.007211, 0.042889]
  normal: [-0.816379, -0.421005, 0.395323]
- body: thdistal
  point: [0.072639, -0.035332, 0.075339]
  normal: [0.424336, 0.754229, -0.501075]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.036], palm)
reference_object:
  kind: sphere
  size: [0.036]
  pos: [0.088, -0.0080294065942868, 0.0572]
  quat: [0.7071067811865476, 0.0, 0.0, 0.7071067811865475]
