# @package _global_
# Table 1 (T-shirt): GfG-MSE, full space, frontal silhouettes
defaults:
  - override /input: silhouette

experiment_name: t1_gfg_full_silhouette
