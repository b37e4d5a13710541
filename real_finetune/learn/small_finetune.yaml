# Fine-tuning the small generator (small.yaml) on the small run's hybrid build
# (dexfactory.learn.small.small_hybrid) for the notebooks and tests: seconds on a CPU.
# The model section comes from the pretrained run, and so do the held-out objects.
train:
  steps: 100
  batch_size: 128
  learning_rate: 0.0005
  warmup_steps: 10
  seed: 0
  checkpoint_every: 50
  log_every: 25
  success_only: true
