# @package _global_
# Beyond the paper's table: GfB-MSE with the paper's own anchor, each garment vertex's closest
# body vertex of the same frame (t1_gfb_full uses one fixed anchor per vertex instead)
defaults:
  - override /representation: gfb

experiment_name: t1_gfb_full_closest
