# The T-shirt dataset (Table 1). Point it anywhere with data.root=DIR.
_target_: garmentnet.data.datamodule.GarmentDataModule
root: ${paths.data_dir}/tshirt-demo
garment: tshirt              # the dataset must hold this garment (null: accept any)
representation: ${representation.name}
input: ${input.name}
views: ${views.name}
split: random                # random (paper: 90/10) | sequence (no sequence in train and test)
test_fraction: 0.1
val: holdout                 # holdout: val_fraction of the training samples | test: validate on the test split
val_fraction: 0.05
seed: ${seed}
batch_size: 32               # the recipe (bench/results/recipe.json): more steps per CPU minute than 64
eval_batch_size: 64
num_workers: 0
pin_memory: false
in_memory: auto              # true | false (read lazily) | auto (memory below memory_limit_gb)
memory_limit_gb: 4.0
on_device: false             # hold the splits on the training device, batches drawn by index there
augment: true                # mask-aware colour + small affine jitter on the training batches (the
                             # recipe: val MSE 0.40 of blind vs 0.49 without, recipe.json); implies on_device
mirror: false                # also train on left-right mirrored samples (flipped images, mirrored
                             # garment labels: data/augment.py MirrorFlip); implies on_device
target_dtype: float16        # on-device training offsets (evaluation splits stay float32)
