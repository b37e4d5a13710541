hand: shadow
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.0, 0.0, -0.15, 0.056906, 0.66729, 0.66729, 0.0, 0.0, 0.087266, 0.087266, 0.15, 0.084569, 0.301438, 0.301438, 0.087266,
  0.15, 0.293496, 0.361579, 0.361579, 0.959934, 1.134434, 0.033244, -0.208441, -0.174534]
contacts:
- body: ffproximal
  point: [0.127687, -0.033485, 0.009706]
  normal: [0.024114, 0.491429, 0.870584]
- body: ffmiddle
  point: [0.14532, -0.036091, 0.017672]
  normal: [-0.494746, 0.576339, 0.65043]
- body: ffdistal
  point: [0.154004, -0.037551, 0.034623]
  normal: [-0.762123, 0.628941, 0.153625]
- body: mfproximal
  point: [0.12852, -0.012238, 0.008915]
  normal: [0.0, -0.137512, 0.9905]
- body: mfmiddle
  point: [0.140762, -0.012155, 0.008317]
  normal: [-0.359816, -0.128302, 0.92416]
- body: rfproximal
  point: [0.133542, 0.000442, 0.011079]
  normal: [-0.149046, -0.503364, 0.851123]
- body: rfmiddle
  point: [0.141743, -0.000826, 0.013359]
  normal: [-0.395437, -0.469327, 0.789532]
- body: lfmiddle
  point: [0.14077, 0.013866, 0.033068]
  normal: [-0.366348, -0.908703, 0.200122]
- body: lfdistal
  point: [0.146134, 0.013093, 0.039905]
  normal: [-0.511223, -0.859438, -0.004222]
- body: thdistal
  point: [0.101738, -0.018074, 0.059383]
  normal: [0.805764, 0.046772, -0.590387]
required_groups: [index, middle, ring, little, thumb]
source: scenes/templates/make_templates.py (sphere [0.03323842716217042], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.03323842716217042]
  pos: [0.12851984476324319, -0.01651984822576822, 0.03975962069772064]
  quat: [1.0, 0.0, 0.0, 0.0]
