hand: leap
feix_id: 14
name: Tripod
generation: 0
q: [1.432749, 0.0, 0.675901, 0.410747, 0.436444, 0.0, 0.325775, 0.442624, 1.178503, 0.0, 0.988753, 1.075103, 1.697272, 0.092118,
  1.770224, -1.147895]
contacts:
- body: if_px
  point: [0.010863, 0.0047, 0.058617]
  normal: [0.183426, 0.982703, -0.025483]
- body: mf_px
  point: [0.020286, 0.0241, 0.042287]
  normal: [-0.376456, -0.454878, 0.807073]
- body: th_ds
  point: [-0.003467, 0.015026, 0.070163]
  normal: [0.809029, 0.001079, -0.587767]
required_groups: [index, middle, thumb]
source: scenes/templates/make_templates.py (sphere [0.019700676345652157], pad:index,middle)
reference_object:
  kind: sphere
  size: [0.019700676345652157]
  pos: [0.012794600417443399, 0.015047317927307591, 0.05834879043828333]
  quat: [1.0, 0.0, 0.0, 0.0]
