# @package _global_
# Table 2 (dress): GfG-MSE+normals, full space, frontal view
defaults:
  - override /data: dress
  - override /loss: normals

experiment_name: t2_gfg_full_normals
