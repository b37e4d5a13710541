hand: shadow
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.0, 0.0, -0.25, 0.582134, 0.583793, 0.583793, 0.0, 0.297143, 0.54395, 0.54395, 0.25, 0.341837, 0.378833, 0.378833, 0.087266,
  0.25, 0.312185, 0.353542, 0.353542, 0.959934, 1.134434, 0.122134, -0.241038, -0.174534]
contacts:
- body: ffmiddle
  point: [0.136442, -0.036397, 0.047169]
  normal: [-0.373057, 0.893592, 0.249643]
- body: ffdistal
  point: [0.136006, -0.036424, 0.057183]
  normal: [-0.369226, 0.923273, -0.106013]
- body: mfdistal
  point: [0.153295, -0.011, 0.049104]
  normal: [-0.982798, 0.0, 0.184686]
- body: rfmiddle
  point: [0.144861, -0.005191, 0.034914]
  normal: [-0.685518, -0.209336, 0.697311]
- body: rfdistal
  point: [0.150417, -0.006482, 0.042698]
  normal: [-0.892562, -0.164064, 0.42002]
- body: lfdistal
  point: [0.14548, 0.007156, 0.047718]
  normal: [-0.713277, -0.659341, 0.237708]
- body: thdistal
  point: [0.09997, -0.014415, 0.063671]
  normal: [0.932647, 0.123115, -0.339135]
required_groups: [index, middle, ring, little, thumb]
source: scenes/templates/make_templates.py (sphere [0.027737007141113285], pad:middle)
reference_object:
  kind: sphere
  size: [0.027737007141113285]
  pos: [0.1258389493967449, -0.011, 0.05426400980396243]
  quat: [1.0, 0.0, 0.0, 0.0]
