# The paper's setting (Sec. 4.1): a garment on a uniform background, no user input: a GMM background
# model + graph cut (OpenCV GrabCut), seeded by the image border (sure background) and a skin-colour prior.
name: grabcut
border: 0.03          # sure-background frame, fraction of the shorter side (keep the garment off the border)
skin: true            # start skin-coloured pixels as probable background (arms, face, legs)
iterations: 5         # GrabCut EM iterations
max_side: 224         # cut at most at this resolution; the mask is scaled back
