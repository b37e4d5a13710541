hand: leap
feix_id: 15
name: Fixed Hook
generation: 0
q: [0.180366, 0.0, 0.0, 0.932346, 0.180134, 0.0, 0.0, 0.926796, 0.180157, 0.0, 0.0, 0.926756, 0.0, 0.0, 0.0, 0.0]
contacts:
- body: if_md
  point: [0.067189, 0.0052, 0.042698]
  normal: [-0.179395, -0.0, 0.983777]
- body: if_ds
  point: [0.076929, -0.0076, 0.052144]
  normal: [-0.977803, -0.0, 0.209526]
- body: mf_md
  point: [0.067186, 0.0506, 0.042697]
  normal: [-0.179167, -0.0, 0.983819]
- body: mf_ds
  point: [0.076922, 0.0378, 0.052111]
  normal: [-0.977232, -0.0, 0.212175]
- body: rf_md
  point: [0.067186, 0.096, 0.042697]
  normal: [-0.17919, -0.0, 0.983814]
- body: rf_ds
  point: [0.076922, 0.0832, 0.052112]
  normal: [-0.977233, -0.0, 0.21217]
required_groups: [index, middle, ring]
source: scenes/templates/make_templates.py (capsule [0.012, 0.09], palm)
reference_object:
  kind: capsule
  size: [0.012, 0.09]
  pos: [0.065, 0.0224, 0.0547]
  quat: [0.7071067811865476, -0.7071067811865475, 0.0, 0.0]
