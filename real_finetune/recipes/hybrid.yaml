# The default hybrid recipe: real data's share of a type grows with its measured transfer gap;
# the first seed's modality policy (sim + real for vision-proprioception, real alone for tactile).
name: hybrid
types: []                     # empty: every grasp type found in the inputs
base_real_weight: 0.2         # real share of a type that transfers (gap <= 0)
gap_gain: 1.0                 # + this x the gap (sim - real success)
max_real_weight: 0.9
overrides: {}                 # e.g. {tip_pinch: {real: 0.8}}
tactile: mask                 # sim tactile masked (real alone trains the tactile pathway); 'proxy' keeps it
vision_proprio: sim+real
sim_success_only: true        # only validated sim grasps enter the hybrid
split_targets: {train: 80, val: 10, test: 10}
seed: 0
