# A CPU-sized run (tests, smoke checks): 8 parallel environments, 1 s episodes, a small network, and a 5 ms
# Newton step with 10 iterations (6 went unstable in a scripted grasp-and-lift with the protocol's
# elliptic cones; so did a 10 ms step). The prior term outweighs the limit penalty here, so the
# return of so short a run has one clear slope to climb. Two checkpoints, so the tests can resume
# from the first (a second brax iteration compiled its training step again on this CPU: ~110 s).
# The default randomisation preset: 64 worlds drawn from it, each reset picks one.
seed: 0
env:
  object: tennis_ball
  episode_steps: 20
  hold_steps: 5
  joint_delta: 0.2
  w_prior: 2.0
  w_limit: 0.1
  randomization: default
  worlds: 64
  physics: {timestep: 0.005, iterations: 10, ls_iterations: 10}
ppo:
  num_timesteps: 3200
  num_envs: 8
  unroll_length: 5
  batch_size: 8
  num_minibatches: 4
  num_updates_per_batch: 4
  learning_rate: 0.003
  init_noise_std: 0.5
  entropy_cost: 0.001
  policy_hidden: [32, 32]
  value_hidden: [32, 32]
  num_checkpoints: 2
