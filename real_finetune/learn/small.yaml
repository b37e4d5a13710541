# A small generator for the small synthesis run of the notebooks and tests
# (dexfactory/learn/small.py): trains in well under a minute on a CPU.
model:
  points: 128
  encoder_width: 64
  type_dim: 16
  hidden: 128
  depth: 2
  flow_steps: 16
train:
  steps: 300
  batch_size: 128
  learning_rate: 0.002
  warmup_steps: 20
  seed: 0
  checkpoint_every: 100
  log_every: 50
  success_only: true
  holdout_objects: [tennis_ball]   # the small run's held-out object (baseball holds two types: keep it to learn from)
