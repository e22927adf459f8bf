# @package _global_
# Baseline (T-shirt, not a paper row): GfG-MSE, front+back stacked into 6 input channels (early fusion)
defaults:
  - override /views: front+back
  - override /model: channel_concat

experiment_name: t1_gfg_full_channelconcat
# at the rows' peak lr 1e-3 the 6-channel tower never left the input-blind plateau in a CPU run
# (its validation MSE stayed at blind for all 16 epochs); at 3e-4 it learns
# (bench/results/data_recipe.json, variant cc_lr3e-4)
optimizer:
  lr: 3.0e-4
