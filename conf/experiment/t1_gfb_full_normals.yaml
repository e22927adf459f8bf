# @package _global_
# Table 1 (T-shirt): GfB-MSE+normals, full space, frontal view, the paper's closest-vertex anchor
defaults:
  - override /representation: gfb
  - override /loss: normals

experiment_name: t1_gfb_full_normals
