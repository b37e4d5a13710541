hand: leap
feix_id: 13
name: Precision Sphere
generation: 0
q: [0.690797, 0.25, 0.577612, 0.556558, 0.635334, 0.0, 0.529709, 0.501849, 0.69767, -0.25, 0.574258, 0.558664, 1.976853, -0.027703,
  1.104462, -1.167842]
contacts:
- body: if_ds
  point: [0.025282, 0.014896, 0.120247]
  normal: [-0.699025, 0.668704, -0.253376]
- body: mf_ds
  point: [0.035388, 0.037775, 0.114879]
  normal: [-0.995383, -0.002223, -0.095953]
- body: rf_ds
  point: [0.025047, 0.060593, 0.120643]
  normal: [-0.692143, -0.671358, -0.264983]
- body: th_ds
  point: [-0.032374, 0.037712, 0.109264]
  normal: [0.99761, -0.000387, 0.069102]
required_groups: [index, middle, ring, thumb]
source: scenes/templates/make_templates.py (sphere [0.03390026760101318], pad:index,middle,ring)
reference_object:
  kind: sphere
  size: [0.03390026760101318]
  pos: [0.0014449392549357731, 0.03769935211677151, 0.11160670406671404]
  quat: [1.0, 0.0, 0.0, 0.0]
