hand: shadow
feix_id: 24
name: Tip Pinch
generation: 0
q: [0.0, 0.0, 0.0, 1.329964, 0.219786, 0.219786, 0.0, 0.815943, 0.815943, 0.815943, 0.0, 0.815943, 0.815943, 0.815943, 0.087266,
  0.0, 0.815943, 0.815943, 0.815943, 0.753437, 1.134434, 0.034812, -0.610834, -0.174534]
contacts:
- body: ffdistal
  point: [0.094768, -0.033, 0.082703]
  normal: [-0.980316, 0.0, -0.197433]
- body: thdistal
  point: [0.078239, -0.035479, 0.081273]
  normal: [0.955312, 0.293783, -0.032712]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (sphere [0.008437973022460937], pad:index)
reference_object:
  kind: sphere
  size: [0.008437973022460937]
  pos: [0.08629957862516395, -0.033, 0.08099720528649754]
  quat: [1.0, 0.0, 0.0, 0.0]
