hand: leap
feix_id: 4
name: Adducted Thumb
generation: 0
q: [1.01434, 0.0, 1.347779, 0.50796, 1.011288, 0.0, 1.349605, 0.505998, 1.011593, 0.0, 1.349423, 0.505759, 1.106206, 0.242195,
  0.529506, 0.982921]
contacts:
- body: palm
  point: [-0.022, -0.025, 0.0345]
  normal: [0.0, -0.0, 1.0]
- body: if_px
  point: [-0.000215, 0.0047, 0.048161]
  normal: [-0.900195, -0.0, 0.435487]
- body: if_md
  point: [-0.00499, 0.0052, 0.075913]
  normal: [-0.702901, 0.0, -0.711288]
- body: if_ds
  point: [-0.021123, -0.0076, 0.082884]
  normal: [-0.036247, 0.0, -0.999343]
- body: mf_px
  point: [-0.000225, 0.0501, 0.04814]
  normal: [-0.899778, -0.0, 0.436349]
- body: mf_md
  point: [-0.004969, 0.0506, 0.075892]
  normal: [-0.703773, 0.0, -0.710425]
- body: mf_ds
  point: [-0.021065, 0.0378, 0.082882]
  normal: [-0.038625, 0.0, -0.999254]
- body: rf_px
  point: [-0.000224, 0.0955, 0.048142]
  normal: [-0.89982, -0.0, 0.436262]
- body: rf_md
  point: [-0.004971, 0.096, 0.075894]
  normal: [-0.703685, 0.0, -0.710512]
- body: rf_ds
  point: [-0.021065, 0.0832, 0.082882]
  normal: [-0.038642, 0.0, -0.999253]
- body: th_ds
  point: [-0.025927, -0.01937, 0.082576]
  normal: [0.162314, 0.0, -0.986739]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.024, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.024, 0.09]
  pos: [-0.022, 0.0224, 0.0587]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
