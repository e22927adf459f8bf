defaults:
  - default
  - _self_
early_stopping:
  _target_: lightning.pytorch.callbacks.EarlyStopping
  monitor: val/mse_mm2
  mode: min
  patience: 10
  min_delta: 0.0
