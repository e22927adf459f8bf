# @package _global_
# Table 1 (T-shirt): GfB-MSE, full space, frontal view
defaults:
  - override /representation: gfb

experiment_name: t1_gfb_full
