# @package _global_
# Debugging defaults: one CPU process, one epoch, anomaly detection, no multiprocess loading.
task_name: debug
trainer:
  max_epochs: 1
  accelerator: cpu
  devices: 1
  detect_anomaly: true
data:
  num_workers: 0
  pin_memory: false
hydra:
  job_logging:
    root:
      level: DEBUG
