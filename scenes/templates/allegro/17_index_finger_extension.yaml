hand: allegro
feix_id: 17
name: Index Finger Extension
generation: 0
q: [0.0, 0.152273, 0.162173, 0.153073, 0.0, 1.422007, 1.621734, 1.441839, 0.0, 1.217448, 1.621734, 1.440895, 0.707081, 0.297389,
  1.114066, 0.973934]
contacts:
- body: palm
  point: [0.0, 0.0, 0.0111]
  normal: [0.051478, -0.0, 0.998674]
- body: ff_base
  point: [0.0005, -0.043679, 0.0098]
  normal: [-1.8e-05, -0.0, 1.0]
- body: mf_proximal
  point: [0.01041, 0.0, 0.021479]
  normal: [-0.997661, 0.0, -0.068358]
- body: mf_distal
  point: [-0.00794, 0.0, 0.026199]
  normal: [0.842377, 0.0, -0.538889]
- body: rf_proximal
  point: [0.009091, 0.058233, 0.016057]
  normal: [-0.875459, -0.0, 0.483292]
- body: rf_distal
  point: [-0.0071, 0.043014, 0.026954]
  normal: [0.777168, 0.0, -0.629293]
- body: th_distal
  point: [-0.0066, -0.057895, 0.027408]
  normal: [0.732009, 0.0, -0.681295]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0095, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0095, 0.09]
  pos: [0.0005000000000000004, 0.0, 0.0208]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
