# Garment from body, crack-free (the GfB rows): offsets from one body vertex per garment vertex,
# the reference body's vertex closest to it, the same in every frame (data/representation.py).
name: gfb_fixed
std_mode: axis
