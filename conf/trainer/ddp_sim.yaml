# DDP simulated on one machine: two CPU processes (gloo), spawned; for tests of the DDP code path.
defaults:
  - default
accelerator: cpu
devices: 2
num_nodes: 1
strategy: ddp_spawn
