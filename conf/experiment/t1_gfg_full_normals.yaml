# @package _global_
# Table 1 (T-shirt): GfG-MSE+normals (linear cosine term), full space, frontal
defaults:
  - override /loss: normals

experiment_name: t1_gfg_full_normals
