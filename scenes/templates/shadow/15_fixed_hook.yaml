hand: shadow
feix_id: 15
name: Fixed Hook
generation: 0
q: [0.0, 0.0, 0.0, 0.127378, 0.087266, 0.087266, 0.0, 0.14081, 0.087266, 0.087266, 0.0, 0.127378, 0.087266, 0.087266, 0.087266,
  0.0, 0.010997, 0.087266, 0.087266, 0.0, 0.087266, 0.0, 0.0, 0.0]
contacts:
- body: ffmiddle
  point: [0.159702, -0.033, 0.019303]
  normal: [-0.221475, -0.0, 0.975166]
- body: mfmiddle
  point: [0.158566, -0.011, 0.019039]
  normal: [-0.12776, -0.0, 0.991805]
- body: rfmiddle
  point: [0.159702, 0.011, 0.019303]
  normal: [-0.221475, -0.0, 0.975166]
- body: lfmiddle
  point: [0.158237, 0.031927, 0.018429]
  normal: [-0.096443, -0.0, 0.995338]
- body: lfdistal
  point: [0.161952, 0.031832, 0.019849]
  normal: [-0.399871, -0.0, 0.916572]
required_groups: [index, middle, ring, little]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.157, -2.940659428679951e-05, 0.0312]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
