# A SLURM cluster through submitit: python generate.py -m size=paper jobs=64 job='range(0,64)' hydra/launcher=slurm
defaults:
  - submitit_slurm
timeout_min: 720
cpus_per_task: 4
mem_gb: 16
array_parallelism: 64
