# @package _global_
# Table 1 (T-shirt): GfB-MSE+normals, full space, frontal view
defaults:
  - override /representation: gfb_blend   # the paper's per-frame closest vertex: t1_gfb_full_closest
  - override /loss: normals

experiment_name: t1_gfb_full_normals
