# Compact full-space model: SqueezeNet trunk + low-rank decoder initialised from the PCA basis of
# the training targets (k = 512 code; 11.4 M parameters = 45.8 MB vs 637 MB for the flatten head).
# python train.py model=squeezenet_compact [model.rank=256] [model.channels_last=true] [+model.compile=true]
_target_: garmentnet.models.SqueezeNetRegressor
in_channels: ${input.channels}
head: lowrank
rank: 512
dropout: 0.2
channels_last: false   # NHWC weights/activations; torch.compile: +model.compile=true (GarmentModule)
