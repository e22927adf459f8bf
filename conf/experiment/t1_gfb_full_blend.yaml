# @package _global_
# Beyond the paper's table: GfB-MSE with this project's anchor, a fixed blend of the 64
# reference-body vertices nearest each garment vertex, the same in every frame (the paper's
# closest vertex of each frame switches between frames and opens seams: t1_gfb_full)
defaults:
  - override /representation: gfb_blend

experiment_name: t1_gfb_full_blend
