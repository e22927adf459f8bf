# @package _global_
# the paper's scale: every shipped CMU clip whole (469 s) on 7 bodies, ~99k T-shirt frames: for a GPU or a cluster
# (python generate.py -m size=paper jobs=64 job='range(0,64)' hydra/launcher=submitit_slurm)
size:
  name: paper
body:
  num_bodies: 7
motion:
  max_frames: null
  chunk_frames: 120
render:
  spp: 32
