# Train one model:     python train.py data.root=DIR [experiment=t1_gfg_full] [model.head=pooled] [trainer=gpu]
# A whole table:       python train.py -m experiment='glob(t1_*)' data.root=DIR [hydra/launcher=joblib]
# Resume a run:        python train.py ... hydra.run.dir=THAT_RUN_DIR   (continues from checkpoints/last.ckpt)
# Everything a run writes (checkpoints/, tensorboard/, .hydra/, train.log) goes to ${paths.output_dir}.
defaults:
  - _self_
  - data: tshirt
  - representation: gfg
  - space: full
  - input: rgb
  - views: front
  - model: squeezenet
  - loss: mse
  - trainer: cpu
  - logger: tensorboard
  - callbacks: default
  - scheduler: onecycle     # the learning-rate schedule (scheduler=constant: a fixed lr)
  - paths: default
  - experiment: null
  - debug: null

task_name: train
experiment_name: default   # experiment files set it; it names the run directory and the results row
tags: []
seed: 42                   # one seed for the split, the initialization, the data order
resume: true               # continue from ${paths.output_dir}/checkpoints/last.ckpt if it exists
ckpt_path: null            # or resume from this checkpoint explicitly
skip_finished: false       # true: a run dir holding a finished fit of the same config is not trained again

optimizer:
  _target_: torch.optim.Adam
  lr: 1.0e-3
  weight_decay: 0.0
  fused: true             # one kernel for the whole step (the flatten head's 159 M parameters: docs/performance.md)
media_every_n_epochs: 1    # TensorBoard input grids + mesh renders every n validation epochs (0: off)

hydra:
  run:
    dir: ${paths.log_dir}/${task_name}/runs/${experiment_name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${paths.log_dir}/${task_name}/multiruns/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${experiment_name}
  job:
    chdir: false
