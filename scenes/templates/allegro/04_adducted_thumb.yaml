hand: allegro
feix_id: 4
name: Adducted Thumb
generation: 0
q: [0.0, 1.522734, 1.179771, 0.308157, 0.0, 1.522734, 1.224355, 0.077911, 0.0, 1.522734, 1.179771, 0.308157, 0.813849, 0.614763,
  0.600384, 1.193067]
contacts:
- body: palm
  point: [-0.024, -0.0565, 0.0111]
  normal: [0.0, -0.0, 1.0]
- body: ff_medial
  point: [-0.01368, -0.056241, 0.057189]
  normal: [-0.426443, 0.0, -0.904514]
- body: ff_distal
  point: [-0.025427, -0.041348, 0.059458]
  normal: [0.05895, 0.0, -0.998261]
- body: mf_medial
  point: [-0.014699, 0.01375, 0.057641]
  normal: [-0.384351, 0.0, -0.923187]
- body: mf_distal
  point: [-0.024206, 0.0, 0.059499]
  normal: [0.008528, 0.0, -0.999964]
- body: rf_medial
  point: [-0.01368, 0.056241, 0.057189]
  normal: [-0.426443, 0.0, -0.904514]
- body: rf_distal
  point: [-0.025427, 0.041348, 0.059458]
  normal: [0.05895, 0.0, -0.998261]
- body: th_distal
  point: [-0.030258, -0.06449, 0.058656]
  normal: [0.258823, 0.0, -0.965925]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.024, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.024, 0.09]
  pos: [-0.024, 0.0, 0.0353]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
