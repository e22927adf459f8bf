# @package _global_
# Table 1 (T-shirt): GfG-MSE+normalsExp (Eq. 3, cubic, k = 3), full space, frontal
defaults:
  - override /loss: normals_exp

experiment_name: t1_gfg_full_normalsexp
