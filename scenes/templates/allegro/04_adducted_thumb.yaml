hand: allegro
feix_id: 4
name: Adducted Thumb
generation: 0
q: [0.0, 1.522734, 1.05532, 0.345232, 0.0, 1.522734, 1.113014, 0.081603, 0.0, 1.522734, 1.05532, 0.345232, 0.499315, 1.075734,
  0.559693, 1.14669]
contacts:
- body: palm
  point: [-0.02375, 0.0, 0.0111]
  normal: [-0.102454, -0.0, 0.994738]
- body: ff_medial
  point: [-0.012988, -0.052851, 0.061037]
  normal: [-0.502679, 0.0, -0.864473]
- body: ff_distal
  point: [-0.026301, -0.041334, 0.064684]
  normal: [-0.007418, 0.0, -0.999972]
- body: mf_medial
  point: [-0.014446, 0.0, 0.061646]
  normal: [-0.451127, 0.0, -0.89246]
- body: mf_distal
  point: [-0.022477, 0.0, 0.064255]
  normal: [-0.150334, 0.0, -0.988635]
- body: rf_medial
  point: [-0.012988, 0.052851, 0.061037]
  normal: [-0.502679, 0.0, -0.864473]
- body: rf_distal
  point: [-0.026301, 0.041334, 0.064684]
  normal: [-0.007418, 0.0, -0.999972]
- body: th_medial
  point: [-0.05273, -0.082275, 0.043412]
  normal: [0.977867, 0.0, -0.209227]
- body: th_distal
  point: [-0.048578, -0.083113, 0.052551]
  normal: [0.831498, 0.0, -0.555528]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.0265, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.0265, 0.09]
  pos: [-0.0265, 0.0, 0.0378]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
