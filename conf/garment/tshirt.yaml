# newton's unisex_shirt.usd (6436 vertices), fitted and settled on the male reference body
defaults:
  - material: cotton_jersey   # its fabric (conf/garment/material/; garment/material=NAME picks another)
  - _self_

name: tshirt
template: tshirt      # a built-in name, or a path to a user mesh (OBJ/PLY/USD) fitted the same way
gender: male
camera:               # framing of the front/back cameras (root frame offset of the target, fov)
  target_offset: [0.0, 0.0, 0.2]
  fov_deg: 25.0
  distance: 2.6
