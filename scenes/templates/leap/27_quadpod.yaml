hand: leap
feix_id: 27
name: Quadpod
generation: 0
q: [0.779625, 0.0, 0.608631, 0.486916, 0.515308, 0.0, 0.342882, 0.269906, 0.752938, 0.0, 0.631351, 0.763403, 1.942456, 0.133994,
  1.382685, -1.044873]
contacts:
- body: if_md
  point: [0.023635, 0.0092, 0.076115]
  normal: [-0.277513, 0.957767, 0.075288]
- body: mf_px
  point: [0.030651, 0.037799, 0.051342]
  normal: [-0.492803, -3.0e-06, 0.870141]
- body: mf_md
  point: [0.040297, 0.037799, 0.062695]
  normal: [-0.846854, -3.0e-06, 0.531826]
- body: rf_md
  point: [0.02462, 0.066, 0.075135]
  normal: [-0.310519, -0.944399, 0.108116]
- body: th_ds
  point: [-0.012832, 0.037874, 0.089055]
  normal: [0.934958, -0.002483, -0.354751]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.029660688063248574], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.029660688063248574]
  pos: [0.015348001254058, 0.03779927053320627, 0.07836297261231719]
  quat: [1.0, 0.0, 0.0, 0.0]
