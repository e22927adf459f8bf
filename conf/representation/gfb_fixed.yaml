# Garment from body, crack-free, one anchor: offsets from one body vertex per garment vertex, the
# reference body's vertex closest to it, the same in every frame (data/representation.py). The GfB
# rows use gfb_blend, which also keeps neighbours anchored to two body parts moving together.
name: gfb_fixed
std_mode: axis
