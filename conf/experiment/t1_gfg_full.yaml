# @package _global_
# Table 1 (T-shirt): GfG-MSE, full space, frontal view (Eq. 1)

experiment_name: t1_gfg_full
