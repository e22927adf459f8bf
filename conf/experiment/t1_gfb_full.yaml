# @package _global_
# Table 1 (T-shirt): GfB-MSE, full space, frontal view
defaults:
  - override /representation: gfb_blend   # the paper's per-frame closest vertex: t1_gfb_full_closest

experiment_name: t1_gfb_full
