# @package _global_
# `make reproduce` (docs/results.md): the T-shirt set of Table 1, sized so that both datasets and
# all rows on two splits run on a 2-core CPU in well under 2.5 h.
# 7 male bodies x 7 motions (6 built-in + the CMU fixture trial, added by the reproduce script)
# x 16 recorded frames = 784 frames. Every sequence also simulates 16 unrecorded lead-in and hold
# frames (and each body once its 13-frame morph from the reference body), so more bodies x
# motions cost more than longer sequences; 49 sequences keep ~5 whole sequences for the
# sequence-level test split.
size:
  name: repro
body:
  num_bodies: 7
motion:
  names: [walk, run, jump, turn, dance, boxing]
  max_frames: 16
