hand: allegro
feix_id: 1
name: Large Diameter
generation: 0
q: [0.0, 1.522734, 0.824304, 0.0, 0.0, 1.522734, 0.497999, 0.71949, 0.0, 1.17996, 0.766799, 0.762463, 0.350266, -0.017734,
  1.556734, 1.631734]
contacts:
- body: palm
  point: [-0.035625, 0.0, 0.0111]
  normal: [-0.078086, 0.024555, 0.996644]
- body: ff_medial
  point: [-0.015188, -0.028504, 0.074472]
  normal: [-0.754697, 0.237326, -0.611645]
- body: ff_distal
  point: [-0.023671, -0.038446, 0.079639]
  normal: [-0.634811, 0.199626, -0.746434]
- body: mf_medial
  point: [0.00252, 0.01375, 0.066965]
  normal: [-0.863456, 0.271527, -0.425108]
- body: mf_distal
  point: [-0.021025, 0.0, 0.085674]
  normal: [-0.416101, 0.130849, -0.899855]
- body: rf_proximal
  point: [0.019941, 0.059182, 0.041179]
  normal: [-0.928218, 0.291892, 0.230674]
- body: rf_medial
  point: [0.017987, 0.059011, 0.064189]
  normal: [-0.892073, 0.280526, -0.354274]
- body: rf_distal
  point: [-0.006479, 0.046186, 0.085597]
  normal: [-0.417264, 0.131215, -0.899263]
- body: th_distal
  point: [-0.035474, -0.069473, 0.018887]
  normal: [-0.582245, 0.183096, 0.792128]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.039, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.039, 0.09]
  pos: [-0.039, 0.0, 0.0503]
  quat: [0.7071067811865476, -0.6745407470231507, 0.21211973176828638, 0.0]
