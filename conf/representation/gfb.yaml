# Garment from body: offsets from each garment vertex's closest body vertex of the same frame.
name: gfb
std_mode: axis
