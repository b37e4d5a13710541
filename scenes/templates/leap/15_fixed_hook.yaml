hand: leap
feix_id: 15
name: Fixed Hook
generation: 0
q: [0.180366, 0.0, 0.0, 0.932346, 0.180134, 0.0, 0.0, 0.926796, 0.180157, 0.0, 0.0, 0.926756, 0.0, 0.0, 0.0, 0.0]
contacts:
- body: if_md
  point: [0.067001, -0.0078, 0.042664]
  normal: [-0.164034, -0.0, 0.986455]
- body: if_ds
  point: [0.076709, -0.0076, 0.050558]
  normal: [-0.942739, -0.0, 0.333531]
- body: mf_md
  point: [0.066907, 0.0376, 0.042647]
  normal: [-0.15627, -0.0, 0.987714]
- body: mf_ds
  point: [0.0767, 0.0378, 0.05056]
  normal: [-0.94271, -0.0, 0.333614]
- body: rf_md
  point: [0.066916, 0.083, 0.042648]
  normal: [-0.157047, -0.0, 0.987591]
- body: rf_ds
  point: [0.0767, 0.0832, 0.05056]
  normal: [-0.942718, -0.0, 0.333591]
required_groups: [index, middle, ring]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.065, 0.0224, 0.0547]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
