# @package _global_
# a few hundred samples, minutes on a CPU: 2 bodies x 3 motions x 40 frames
size:
  name: demo
body:
  num_bodies: 2
motion:
  names: [walk, jump, dance]
  max_frames: 40
