# @package _global_
# `make reproduce`: the dress set of Table 2 — 1 female body (as in the paper) x 7 motions
# x 48 frames in chunks of 24 = 14 sequences, 336 frames (VBD 40 x 2 for the dress).
size:
  name: repro_dress
body:
  num_bodies: 1
motion:
  names: [walk, run, jump, turn, dance, boxing]
  max_frames: 48
  chunk_frames: 24
