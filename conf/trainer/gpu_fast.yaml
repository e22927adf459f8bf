# One GPU, bf16 autocast; pair with data.on_device=true model.channels_last=true [model.compile=true]
defaults:
  - default
accelerator: gpu
devices: 1
precision: bf16-mixed
log_every_n_steps: 50
