# Garment from body as the paper defines it: offsets from each garment vertex's closest body
# vertex of the same frame (its anchor switches between frames, which opens seams: gfb_fixed).
name: gfb
std_mode: axis
