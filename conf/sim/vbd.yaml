# Newton cloth, VBD solver, world coordinates, gravity on; the body is a kinematic collider
# following the skinned anny mesh. The fabric (and its friction on skin) is the garment's
# `material` group; a garment's own `sim:` block overrides these settings (the dress).
# VBD converges through substeps far more than through iterations (bench/bench_cloth_physics.py;
# the sweep figure is in docs/generator.md). The cloth is simulated on a ~1,600-vertex decimated
# copy of the template and the template's vertices carried on it (synth/cloth/proxy.py): support
# crosses a coarser mesh in fewer substeps, so 30 x 1 hangs it as 40 x 1 hangs the full shirt
# (bench/results/generate.json has the cost and the per-vertex distance to the full simulation).
solver: vbd
substeps: 30
iterations: 1
cloth_vertices: 1600  # null: simulate the template itself
device: null          # null: cuda when present, else cpu
gravity: [0.0, 0.0, -9.81]   # m/s², world, z up
contact:              # cloth-body contact (ClothParams fields; see synth/cloth/simulate.py)
  particle_radius: 8.0e-3    # m, cloth keeps this far off the skin
  contact_gap: 1.0e-2        # m, detection distance beyond it
  contact_ke: 2.0e3          # N/m: stiffer makes VBD's friction stick (tests/synth/test_physics.py)
  contact_kd: 0.1            # N s/m, normal only
morph_frames: 8       # reference body -> this sequence's body, at rest
lead_in_frames: 8     # rest pose -> the motion's first frame
settle_frames: 2      # hold the first frame before recording
max_inside_fraction: 0.01   # a recorded frame with more of the garment inside the body is rejected
# before that check, a frame of the carried template at most this much inside the body (and no
# vertex deeper) is pushed out by the paper's Algorithm 1 (synth/cloth/proxy.py: keep_outside)
push_out_fraction: 0.15
push_out_depth: 0.04        # m
