# @package _global_
# Table 2 (dress): GfG-MSE+normals, viewConcat over front and back views
defaults:
  - override /data: dress
  - override /views: front+back
  - override /model: twoview_concat
  - override /loss: normals

experiment_name: t2_gfg_full_normals_2view_concat
