# One GPU (an H100), issue 24's target run: power and precision types, at most 30 min of
# training (benchmarks/remote/rl.sh stops it there and resumes it over several calls). 2,048
# environments of 5 s episodes; a 5 ms Newton step with 10 iterations (10 physics steps per
# 50 ms action; tiny-cpu.yaml says why not fewer iterations or a longer step), the default
# randomisation preset's 256 worlds. num_timesteps is a ceiling, not the budget: the run stops at
# the time budget first unless the GPU trains faster than ~28k env steps/s. Fifty checkpoints
# (one per 1M env steps): a stop loses at most the steps since the last one.
seed: 0
env:
  episode_steps: 100
  hold_steps: 20
  randomization: default
  worlds: 256
  physics: {timestep: 0.005, iterations: 10, ls_iterations: 10}
ppo:
  num_timesteps: 50_000_000
  num_envs: 2048
  unroll_length: 10
  batch_size: 512
  num_minibatches: 32
  num_updates_per_batch: 4
  learning_rate: 0.0003
  entropy_cost: 0.01
  discounting: 0.97
  policy_hidden: [256, 256, 128]
  value_hidden: [256, 256, 128]
  num_checkpoints: 50
