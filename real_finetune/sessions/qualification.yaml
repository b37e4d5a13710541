# Standardised operator test: pick up 10 objects of varying sizes; > 85% to qualify.
name: qualification
grasp_type: medium_wrap
n_objects: 10
object_set: household
pass_rate: 0.85
