hand: shadow
feix_id: 4
name: Adducted Thumb
generation: 0
q: [0.0, 0.0, 0.0, 1.311122, 0.832302, 0.832302, 0.0, 1.444591, 0.758315, 0.758315, 0.0, 1.311122, 0.832302, 0.832302, 0.087266,
  0.0, 0.815772, 1.089756, 1.089756, -0.321469, 1.057175, -0.100835, 0.298576, 1.003516]
contacts:
- body: palm
  point: [0.0705, -0.01, 0.011]
  normal: [-0.020657, -0.0, 0.999787]
- body: ffproximal
  point: [0.093748, -0.033, 0.030339]
  normal: [-0.979684, -0.0, 0.200548]
- body: ffdistal
  point: [0.076022, -0.033, 0.058729]
  normal: [-0.247944, 0.0, -0.968774]
- body: mfproximal
  point: [0.093722, -0.011, 0.029902]
  normal: [-0.975957, -0.0, 0.217961]
- body: mfmiddle
  point: [0.090018, -0.011, 0.049409]
  normal: [-0.815444, 0.0, -0.578835]
- body: mfdistal
  point: [0.073907, -0.011, 0.059087]
  normal: [-0.161403, 0.0, -0.986889]
- body: rfproximal
  point: [0.093748, 0.011, 0.030339]
  normal: [-0.979684, -0.0, 0.200548]
- body: rfdistal
  point: [0.076022, 0.011, 0.058729]
  normal: [-0.247944, 0.0, -0.968774]
- body: lfproximal
  point: [0.087988, 0.031762, 0.018982]
  normal: [-0.742702, -0.0, 0.669622]
- body: lfdistal
  point: [0.084287, 0.02919, 0.054828]
  normal: [-0.588501, 0.0, -0.808497]
- body: thmiddle
  point: [0.048137, -0.058674, 0.045505]
  normal: [0.904548, 0.0, -0.426371]
required_groups: [index, middle, ring, little, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.024, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.024, 0.09]
  pos: [0.07, -2.940659428679951e-05, 0.035199999999999995]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
