# A mask you made (white = garment; or an RGBA cut-out's alpha), of the photo's size.
# Video: the first frame's mask, propagated to the others.
name: mask
mask: null            # the mask for image= / the first video frame
back_mask: null       # for back_image= (two-view checkpoints)
max_side: 224         # video propagation's cut resolution
