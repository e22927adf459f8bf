# @package _global_
# Table 1 (T-shirt): GfG-MSE+normals, viewMaxPool over front and back views
defaults:
  - override /views: front+back
  - override /model: twoview
  - override /loss: normals

experiment_name: t1_gfg_full_normals_2view_max
