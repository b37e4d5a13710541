hand: shadow
feix_id: 20
name: Writing Tripod
generation: 0
q: [0.0, 0.0, 0.0, 0.977235, 0.142246, 0.142246, 0.0, 1.33518, 1.33518, 1.33518, 0.0, 0.815943, 0.815943, 0.815943, 0.087266,
  0.0, 0.815943, 0.815943, 0.815943, 0.725412, 1.134434, 0.072954, -0.610834, -0.174534]
contacts:
- body: ffproximal
  point: [0.098721, -0.033, 0.021606]
  normal: [-0.828954, 0.0, 0.559316]
- body: thdistal
  point: [0.075177, -0.033667, 0.082926]
  normal: [0.958129, 0.141483, 0.24894]
required_groups: [index, thumb]
source: scenes/templates/make_templates.py (capsule [0.004284893035888673, 0.06], pad:index)
reference_object:
  kind: capsule
  size: [0.004284893035888673, 0.06]
  pos: [0.08024642495798501, -0.033, 0.08196227296604508]
  quat: [0.9919337499512828, 0.0, -0.12675738916365362, 0.0]
