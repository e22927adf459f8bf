# Late fusion: one tower per view, views max-pooled after the last conv layer ("viewMaxPool").
_target_: garmentnet.models.LateFusionRegressor
views: ${views.num}
in_channels: ${input.channels}
pooling: max
head: flatten
dropout: 0.5
shared_towers: false
