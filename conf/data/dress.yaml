# The dress dataset (Table 2).
defaults:
  - tshirt
  - _self_
root: ${paths.data_dir}/dress-demo
garment: dress
