# Late fusion with the views concatenated along channels after the last conv layer ("viewConcat").
defaults:
  - twoview
  - _self_
pooling: concat
