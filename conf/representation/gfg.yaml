# Garment from garment: offsets from the reference garment (template) vertices.
name: gfg
std_mode: axis   # target normalization std: axis (3 values) | coordinate (3n) | none
