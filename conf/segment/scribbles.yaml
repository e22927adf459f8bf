# Cluttered background: red strokes on the garment, blue strokes on the background, drawn on an
# image of the photo's size (a canvas or the photo itself). Video: on the first frame only.
name: scribbles
scribbles: null       # the scribble image (PNG) for image= / the first video frame
back_scribbles: null  # for back_image= (two-view checkpoints)
iterations: 5
max_side: 224
