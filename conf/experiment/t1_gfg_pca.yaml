# @package _global_
# Table 1 (T-shirt): GfG-PCA, frontal view (Eq. 2 on l = 1000 PCA coefficients)
defaults:
  - override /space: pca
  - override /loss: pca

experiment_name: t1_gfg_pca
