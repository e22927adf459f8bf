# A photo of a person (the default): the human parser (garmentnet.segment.person, trained on
# Clothing Co-Parsing) keeps the expected garment (the checkpoint's, or garment=) and leaves out
# trousers, skin, hair, face and background. Several people: the one with the most garment is kept
# (a warning); a garment cut off by the frame: a warning; no person at all (a garment alone on a
# uniform backdrop, the paper's setting): GrabCut with the settings below. Video: every frame parsed.
name: auto
weights: null         # null: the weights shipped in the package (segment/parser.pt)
border: 0.03          # GrabCut fallback: sure-background frame, fraction of the shorter side
skin: true            # GrabCut fallback: skin-coloured pixels start as probable background
iterations: 5
max_side: 224
