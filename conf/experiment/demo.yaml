# @package _global_
# `make demo`: the paper's main row (GfG-MSE, full space, frontal view) on the demo dataset,
# trained for a few minutes on a CPU.
experiment_name: demo
trainer:
  max_epochs: 12
