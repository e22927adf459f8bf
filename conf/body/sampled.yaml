# anny bodies (rig cmu_mb): the reference body first, then seeded samples over weight, muscle,
# height and proportions. The paper used 7 male bodies for the T-shirt, 1 female for the dress.
num_bodies: 7
gender: ${garment.gender}
mesh: null        # a user body: OBJ path ...
skeleton: null    # ... and its JSON skeleton + skinning weights (replaces the sampled bodies)
