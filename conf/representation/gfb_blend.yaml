# Garment from body, the GfB rows: offsets from a fixed blend of the 64 reference-body vertices
# nearest each garment vertex (Gaussian weights, sigma 6 cm), the same in every frame, so the
# anchors move with the body as skinning weights would and the blind mean offset does not shear
# the cloth at the armpit and shoulder (data/representation.py; gfb_fixed: one anchor per vertex).
name: gfb_blend
std_mode: axis
