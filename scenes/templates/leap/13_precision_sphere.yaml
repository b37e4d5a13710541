hand: leap
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.649909, -0.15, 0.559867, 0.68356, 0.473623, 0.0, 0.340731, 0.26664, 1.92846, 0.15, 1.61796, 1.75926, 1.775211, 0.183047,
  1.325175, -0.984076]
contacts:
- body: if_md
  point: [0.033676, 0.005274, 0.073271]
  normal: [-0.469288, 0.828281, 0.306136]
- body: mf_md
  point: [0.042126, 0.03332, 0.060677]
  normal: [-0.727416, -3.0e-06, 0.686197]
- body: th_ds
  point: [-0.013846, 0.029886, 0.096013]
  normal: [0.926543, 0.100574, -0.362495]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.0336605977745499], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.0336605977745499]
  pos: [0.01778603901519677, 0.03331984809850258, 0.08363717332030707]
  quat: [1.0, 0.0, 0.0, 0.0]
