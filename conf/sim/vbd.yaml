# Newton cloth, VBD solver; the body is a kinematic collider following the skinned anny mesh
solver: vbd
substeps: 5
iterations: 5
device: null          # null: cuda when present, else cpu
morph_frames: 8       # reference body -> this sequence's body, at rest
lead_in_frames: 12    # rest pose -> the motion's first frame
settle_frames: 4      # hold the first frame before recording
max_inside_fraction: 0.01
