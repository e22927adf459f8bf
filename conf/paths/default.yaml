# Where things live. root_dir is the directory train.py / evaluate.py are started from.
root_dir: ${hydra:runtime.cwd}
data_dir: ${paths.root_dir}/datasets   # generate.py writes datasets/<garment>-<size> here
log_dir: ${paths.root_dir}/logs
output_dir: ${hydra:runtime.output_dir}  # this run's directory (hydra.run.dir / sweep subdir)
