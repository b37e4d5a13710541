# Fine-tuning a pretrained generator on a hybrid (or any other) grasp set (dexfactory finetune).
# The model section comes from the pretrained run; only train: applies.
train:
  steps: 500
  batch_size: 256
  learning_rate: 0.0003
  warmup_steps: 20
  seed: 0
  checkpoint_every: 100
  log_every: 50
  success_only: true
  holdout_every: 4
