# @package _global_
# Table 1 (T-shirt): GfB-MSE, full space, frontal view, as the paper defines it: offsets from
# each garment vertex's closest body vertex of the same frame (this project's variant, a fixed
# blend of body anchors: t1_gfb_full_blend)
defaults:
  - override /representation: gfb

experiment_name: t1_gfb_full
