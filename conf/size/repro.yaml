# @package _global_
# `make reproduce`: the T-shirt set of Table 1 on the 2-core CPU. 25 male bodies, each playing 9
# of the 72 shipped CMU clips (spread evenly, each from a seeded start frame) for 24 recorded
# frames: 225 (body, clip window) sequences, 5,400 frames, of which a few per cent are rejected
# (the generator's summary counts them). Every sequence is its own lead-in from the rest pose
# (8 + 2 unrecorded frames), so the sequence split holds out whole windows.
size:
  name: repro
body:
  num_bodies: 25
motion:
  names: null
  per_body: 9
  max_frames: 24
  chunk_frames: 24
