# Mitsuba 3: cuda_ad_rgb on a GPU, llvm_ad_rgb with a usable libLLVM, else scalar_rgb
variant: null
resolution: 128       # rendered square, then cropped around the garment (5 px) and resized to 64
spp: 8                # the shaded pass (the masks take 4: render/mitsuba.py MASK_SPP)
draws: 1              # renders per simulated frame (camera, sun, colour drawn anew); a random
                      # split keeps a frame's renders on one side
yaw_deg: 30           # front/back cameras on the pelvis normal, +-yaw and +-pitch
pitch_deg: 10
image_size: 64
pad: 5
randomize: true       # appearance draws per sample (synth/render/appearance.py): a textured garment
                      # (stripes, a print, both, or plain; a fabric weave), a skin tone, sun or an
                      # indoor ceiling light; stored in the dataset's `appearance` array. false:
                      # the paper's look (flat colour, one skin tone, sun and sky)
exclusive: true       # generator jobs on one machine take turns at rendering: two Mitsuba renders at
                      # once run ~3x slower each on the 2-core CPU (synth/render/turns.py)
