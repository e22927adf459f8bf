# @package _global_
# a few batches of two epochs (checkpoints and logging stay on)
defaults:
  - default
trainer:
  max_epochs: 2
  limit_train_batches: 3
  limit_val_batches: 2
  limit_test_batches: 2
