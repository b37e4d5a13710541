# No randomisation: every world gets the protocol's nominal physics.
name: none
tactile_noise: none
