hand: leap
feix_id: 14
name: Tripod
generation: 0
q: [0.471907, 0.0, 0.222623, 0.135289, 0.43673, 0.0, 0.326024, 0.442877, 1.178503, 0.0, 0.988753, 1.075103, 1.697272, 0.092118,
  1.770224, -1.147895]
contacts:
- body: if_px
  point: [0.020319, 0.0047, 0.043645]
  normal: [-0.384996, 0.531717, 0.754357]
- body: mf_px
  point: [0.020304, 0.0241, 0.042307]
  normal: [-0.376492, -0.455783, 0.806545]
- body: th_ds
  point: [-0.003467, 0.015026, 0.070164]
  normal: [0.809029, 0.001079, -0.587767]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.019660946883913018], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.019660946883913018]
  pos: [0.012826934287835143, 0.015047422854944401, 0.05832570494617763]
  quat: [1.0, 0.0, 0.0, 0.0]
