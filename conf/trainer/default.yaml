_target_: lightning.pytorch.Trainer
default_root_dir: ${paths.output_dir}
min_epochs: 1
max_epochs: 100          # the paper: < 100 epochs over 100k samples
accelerator: cpu
devices: 1
precision: 32-true
check_val_every_n_epoch: 1
log_every_n_steps: 10
deterministic: false
gradient_clip_val: null
enable_progress_bar: true
limit_train_batches: null
limit_val_batches: null
limit_test_batches: null
num_sanity_val_steps: 2
enable_model_summary: true
