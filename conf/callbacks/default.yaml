# best.ckpt (lowest val/mse_mm2) and last.ckpt in ${paths.output_dir}/checkpoints
model_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: best
  monitor: val/mse_mm2
  mode: min
  save_top_k: 1
  save_last: true
  save_weights_only: false   # true: no optimizer state (smaller files; last.ckpt then cannot resume exactly)
  auto_insert_metric_name: false
  enable_version_counter: false
  verbose: false
model_summary:
  _target_: lightning.pytorch.callbacks.ModelSummary
  max_depth: 1
