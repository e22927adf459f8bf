# @package _global_
# Baseline (T-shirt, not a paper row): GfG-MSE, front+back stacked into 6 input channels (early fusion)
defaults:
  - override /views: front+back
  - override /model: channel_concat

experiment_name: t1_gfg_full_channelconcat
