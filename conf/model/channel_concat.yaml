# Early-fusion baseline: the views' channels stacked into one 6-channel image for one tower.
_target_: garmentnet.models.ChannelConcatRegressor
views: ${views.num}
in_channels: ${input.channels}
head: flatten
dropout: 0.5
