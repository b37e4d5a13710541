hand: shadow
feix_id: 16
name: Lateral
generation: 0
q: [0.0, 0.0, 0.0, 1.363344, 1.483534, 1.483534, 0.0, 0.815943, 0.815943, 0.815943, 0.0, 0.815943, 0.815943, 0.815943, 0.087266,
  0.0, 0.815943, 0.815943, 0.815943, -0.127595, 0.595725, -0.122134, 0.610834, 0.256845]
contacts:
- body: ffproximal
  point: [0.103445, -0.042, 0.040121]
  normal: [0.0, -1.0, 0.0]
- body: ffmiddle
  point: [0.092307, -0.042, 0.047666]
  normal: [0.0, -1.0, 0.0]
- body: ffdistal
  point: [0.076097, -0.0415, 0.040718]
  normal: [0.0, -1.0, 0.0]
- body: thmiddle
  point: [0.070491, -0.052082, 0.040499]
  normal: [0.0, 1.0, 0.0]
- body: thdistal
  point: [0.092414, -0.051662, 0.050382]
  normal: [0.0, 1.0, 0.0]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (box [0.02, 0.004639694213867189, 0.015], side:index)
reference_object:
  kind: box
  size: [0.02, 0.004639694213867189, 0.015]
  pos: [0.09230747951342616, -0.04683969421386719, 0.04766598845947867]
  quat: [0.0, 0.14682488239714775, 0.0, 0.9891625012651175]
