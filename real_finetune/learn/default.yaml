# Pretraining the type-conditioned grasp generator on a synthesis job (dexfactory train).
# Sized so a run on a few thousand grasps finishes in minutes on a CPU; on a GPU raise
# train.batch_size and train.steps (the step is jit'd and the data sits on the device).
model:
  points: 256            # surface points per object
  encoder_width: 128
  type_dim: 32           # Feix-type embedding
  hidden: 256
  depth: 3
  flow_steps: 32         # Euler steps of the root-pose flow when sampling
  type_conditioning: true
train:
  steps: 3000
  batch_size: 256
  learning_rate: 0.001
  warmup_steps: 100
  weight_decay: 0.0001
  seed: 0
  checkpoint_every: 250
  log_every: 50
  success_only: true     # learn from grasps that passed the six-direction test
  holdout_every: 4       # every 4th object id is held out for `dexfactory evaluate`
