# Single-view SqueezeNet (Fire modules); head: flatten (paper, ~660 MB full space) | pooled (compact)
_target_: garmentnet.models.SqueezeNetRegressor
in_channels: ${input.channels}
head: flatten
dropout: 0.5
