# Multi-GPU / multi-node data parallel: python train.py trainer=ddp trainer.devices=4 [trainer.num_nodes=2]
defaults:
  - default
accelerator: gpu
devices: 4
num_nodes: 1
strategy: ddp
sync_batchnorm: false
