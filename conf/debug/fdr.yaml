# @package _global_
# fast_dev_run: one train and one val batch (Lightning disables checkpoints and loggers)
defaults:
  - default
trainer:
  fast_dev_run: true
