# A production session aimed at the grasp types where sim transfers worst (precision grasps).
name: precision_gap
hand: leap                    # the sim stand-in default (LEAP retargets within 5 mm; see benchmarks)
grasp_types: [tip_pinch, tripod, lateral_pinch, medium_wrap]    # Feix names or ids
objects: []                   # empty: the first `n_objects` of the object set
object_set: household
n_objects: 5
demos_per_hour: 25            # seed: 20-30 demonstrations per hour
warmup_minutes: 5             # not recorded (practice mode)
block_minutes: 60
break_minutes: 10
blocks: 2
rotation_hours: 2.0           # operators rotate every 2 h
operators: [op_a, op_b]
split_targets: {train: 50, val: 10, test: 10}
