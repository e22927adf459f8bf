# @package _global_
# overfit one batch: the loss should go to ~0
defaults:
  - default
trainer:
  max_epochs: 30
  overfit_batches: 1
  detect_anomaly: false
