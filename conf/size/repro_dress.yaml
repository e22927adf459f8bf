# @package _global_
# `make reproduce`: the dress set of Table 2. The paper used one female body; here 4 (the
# reference woman first, then 3 sampled), each playing 18 of the shipped CMU clips for 24
# recorded frames: 72 sequences, 1,728 frames (VBD 30 x 2 for the dress: conf/garment/dress.yaml).
size:
  name: repro_dress
body:
  num_bodies: 4
motion:
  names: null
  per_body: 18
  max_frames: 24
  chunk_frames: 24
