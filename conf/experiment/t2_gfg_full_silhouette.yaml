# @package _global_
# Table 2 (dress): GfG-MSE, full space, frontal silhouettes
defaults:
  - override /data: dress
  - override /input: silhouette

experiment_name: t2_gfg_full_silhouette
