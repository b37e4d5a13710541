hand: allegro
feix_id: 4
name: Adducted Thumb
generation: 0
q: [0.0, 1.522734, 1.179771, 0.308157, 0.0, 1.522734, 1.224355, 0.077911, 0.0, 1.522734, 1.179771, 0.308157, 0.813849, 0.614763,
  0.600384, 1.193067]
contacts:
- body: palm
  point: [-0.02375, 0.0, 0.0111]
  normal: [-0.01033, -0.0, 0.999947]
- body: ff_medial
  point: [-0.013638, -0.052794, 0.057311]
  normal: [-0.425942, 0.0, -0.904751]
- body: ff_distal
  point: [-0.02304, -0.041619, 0.059846]
  normal: [-0.039066, 0.0, -0.999237]
- body: mf_medial
  point: [-0.01066, 0.0, 0.05596]
  normal: [-0.542446, 0.0, -0.840091]
- body: mf_distal
  point: [-0.023396, 0.0, 0.059533]
  normal: [-0.024903, 0.0, -0.99969]
- body: rf_medial
  point: [-0.013638, 0.052794, 0.057311]
  normal: [-0.425942, 0.0, -0.904751]
- body: rf_distal
  point: [-0.02304, 0.041619, 0.059846]
  normal: [-0.039066, 0.0, -0.999237]
- body: th_distal
  point: [-0.031404, -0.065155, 0.058349]
  normal: [0.305849, 0.0, -0.95208]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.024, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.024, 0.09]
  pos: [-0.024, 0.0, 0.0353]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
