# One validated Small Diameter grasp of the allegro hand on the marker, from a synthesis job
# (`dexfactory synth --objects <the marker alone> --types 2`, row 6). Validation holds it with
# the marker turning ~7 deg (its pregrasp touches the palm, which sets the light marker rolling
# before the fingers arrive); tests/mix/test_transfer_hybrid.py replays it on the ideal station.
grasps:
  - hand: allegro
    object: marker
    object_scale: 1.050000
    grasp_type: 2
    expected_success: true
    root_pos: [0.019449, -0.012156, -0.010804]
    root_quat: [0.672289, -0.679069, -0.207744, 0.209129]
    pregrasp_q: [0.369009, 0.965232, -0.086734, 0.740724, 0.382734, 1.029692, -0.086734, 0.657092, -0.055136, 0.959755, -0.086734, 0.737592, 1.308734, 1.036003, -0.101734, 1.148681]
    grasp_q: [-0.000397, 1.521294, 1.618582, 1.226976, 0.000183, 1.522086, 1.620439, 1.154211, 0.000738, 1.522104, 1.621280, 1.228097, 0.757736, 0.223148, 0.899353, 1.299434]
    squeeze_q: [-0.000114, 1.519550, 1.621325, 1.229566, 0.000934, 1.522734, 1.621734, 1.155389, 0.000875, 1.519721, 1.621734, 1.230610, 0.745130, 0.207452, 0.912711, 1.308897]
    note: Small Diameter
