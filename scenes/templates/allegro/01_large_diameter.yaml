hand: allegro
feix_id: 1
name: Large Diameter
generation: 0
q: [0.0, 1.456162, 0.038463, 1.276061, 0.0, 1.520012, 0.0, 1.224326, 0.0, 1.456162, 0.038463, 1.276061, 0.571031, 0.168282,
  0.092695, 0.100391]
contacts:
- body: ff_proximal
  point: [0.010052, -0.058317, 0.054767]
  normal: [-0.995932, -0.0, 0.090113]
- body: ff_medial
  point: [0.010016, -0.058314, 0.054391]
  normal: [-0.995019, -0.0, 0.099682]
- body: ff_distal
  point: [-0.007398, -0.042988, 0.091262]
  normal: [-0.548136, 0.0, -0.836389]
- body: mf_proximal
  point: [0.010054, 0.0, 0.054428]
  normal: [-0.995121, -0.0, 0.098665]
- body: mf_medial
  point: [0.010054, 0.0, 0.054428]
  normal: [-0.995121, -0.0, 0.098665]
- body: mf_distal
  point: [-0.009594, 0.0, 0.092435]
  normal: [-0.494224, 0.0, -0.869335]
- body: rf_proximal
  point: [0.010052, 0.058317, 0.054767]
  normal: [-0.995932, -0.0, 0.090113]
- body: rf_medial
  point: [0.010016, 0.058314, 0.054391]
  normal: [-0.995019, -0.0, 0.099682]
- body: rf_distal
  point: [-0.007398, 0.042988, 0.091262]
  normal: [-0.548136, 0.0, -0.836389]
- body: th_medial
  point: [-0.067844, -0.097138, 0.057762]
  normal: [0.983439, 0.180725, 0.013615]
- body: th_distal
  point: [-0.067911, -0.096323, 0.057216]
  normal: [0.98668, 0.160335, 0.027478]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (capsule [0.039, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.039, 0.09]
  pos: [-0.028999999999999998, 0.0, 0.0583]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
