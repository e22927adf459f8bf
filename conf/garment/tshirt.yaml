# newton's unisex_shirt.usd (6436 vertices), fitted and settled on the male reference body
name: tshirt
template: tshirt      # a built-in name, or a path to a user mesh (OBJ/PLY/USD) fitted the same way
gender: male
