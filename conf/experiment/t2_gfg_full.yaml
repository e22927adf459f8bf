# @package _global_
# Table 2 (dress): GfG-MSE, full space, frontal view
defaults:
  - override /data: dress

experiment_name: t2_gfg_full
