hand: shadow
feix_id: 4
name: Adducted Thumb
generation: 0
q: [0.0, 0.0, 0.0, 1.333344, 0.716753, 0.716753, 0.0, 1.454978, 0.577528, 0.577528, 0.0, 1.333344, 0.716753, 0.716753, 0.087266,
  0.0, 0.895381, 0.967881, 0.967881, -0.667717, 1.010816, -0.085898, 0.04977, 1.482618]
contacts:
- body: palm
  point: [0.0705, -0.01, 0.011]
  normal: [-0.127624, -0.0, 0.991823]
- body: ffproximal
  point: [0.093074, -0.033, 0.030303]
  normal: [-0.957071, -0.0, 0.289854]
- body: ffmiddle
  point: [0.091835, -0.033, 0.050678]
  normal: [-0.893549, 0.0, -0.448966]
- body: ffdistal
  point: [0.077265, -0.033, 0.063391]
  normal: [-0.377366, 0.0, -0.926064]
- body: mfproximal
  point: [0.093874, -0.011, 0.033819]
  normal: [-0.986971, -0.0, 0.160899]
- body: mfmiddle
  point: [0.091688, -0.011, 0.049642]
  normal: [-0.90729, 0.0, -0.420505]
- body: rfproximal
  point: [0.093074, 0.011, 0.030303]
  normal: [-0.957071, -0.0, 0.289854]
- body: rfmiddle
  point: [0.091835, 0.011, 0.050678]
  normal: [-0.893549, 0.0, -0.448966]
- body: rfdistal
  point: [0.077265, 0.011, 0.063391]
  normal: [-0.377366, 0.0, -0.926064]
- body: lfproximal
  point: [0.089073, 0.031527, 0.022292]
  normal: [-0.811265, -0.0, 0.584678]
- body: lfdistal
  point: [0.081808, 0.028739, 0.061056]
  normal: [-0.543739, 0.0, -0.839254]
- body: thhub
  point: [0.038958, -0.060572, 0.034898]
  normal: [0.993138, -0.0, 0.116949]
- body: thmiddle
  point: [0.040262, -0.073976, 0.043276]
  normal: [0.982453, 0.0, -0.18651]
- body: thdistal
  point: [0.046646, -0.080768, 0.056783]
  normal: [0.738494, 0.0, -0.67426]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.027, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.027, 0.09]
  pos: [0.067, -2.940659428679951e-05, 0.0382]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
