hand: leap
feix_id: 4
name: Adducted Thumb
generation: 0
q: [1.01434, 0.0, 1.347779, 0.50796, 1.011288, 0.0, 1.349605, 0.505998, 1.011593, 0.0, 1.349423, 0.505759, 1.106206, 0.242195,
  0.529506, 0.982921]
contacts:
- body: palm
  point: [-0.02, 0.033, 0.0345]
  normal: [-0.082364, -0.0, 0.996602]
- body: if_px
  point: [-0.000215, -0.0083, 0.048161]
  normal: [-0.900194, -0.0, 0.435489]
- body: if_md
  point: [-0.005337, -0.0078, 0.076257]
  normal: [-0.688402, 0.0, -0.725329]
- body: if_ds
  point: [-0.019394, -0.0076, 0.082958]
  normal: [-0.106805, 0.0, -0.99428]
- body: mf_px
  point: [-0.000225, 0.0371, 0.04814]
  normal: [-0.899777, -0.0, 0.43635]
- body: mf_md
  point: [-0.005284, 0.0376, 0.076204]
  normal: [-0.690641, 0.0, -0.723197]
- body: mf_ds
  point: [-0.019345, 0.0378, 0.08295]
  normal: [-0.108818, 0.0, -0.994062]
- body: rf_px
  point: [-0.000224, 0.0825, 0.048142]
  normal: [-0.899819, -0.0, 0.436264]
- body: rf_md
  point: [-0.005289, 0.083, 0.07621]
  normal: [-0.690418, 0.0, -0.723411]
- body: rf_ds
  point: [-0.019346, 0.0832, 0.08295]
  normal: [-0.108792, 0.0, -0.994065]
- body: th_ds
  point: [-0.025098, -0.019616, 0.08272]
  normal: [0.127928, 0.0, -0.991784]
required_groups: [index, middle, ring, thumb, palm]
source: scenes/templates/make_templates.py (capsule [0.024, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.024, 0.09]
  pos: [-0.022, 0.0224, 0.0587]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
