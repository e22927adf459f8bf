# A light cotton single-jersey knit, the T-shirt's fabric. SI units; names are ClothParams fields.
# Sources (order-of-magnitude values for the fabric class, not one measured fabric):
#  - density: fabric mass per unit area (ISO 3801); T-shirt single jersey is sold at
#    140-180 g/m², so 0.16 kg/m².
#  - tri_ke / tri_ka (Lamé mu / lambda of Newton's membrane, N/m; 2D Young's modulus
#    E = 4 mu (mu + lambda) / (2 mu + lambda) = 8e3 N/m, Poisson 1/3): the secant stiffness of
#    a Kawabata KES-FB1 tensile test, where a jersey extends by tens of percent at the 500 gf/cm
#    (490 N/m) maximum load along its courses and a few percent along its wales; 8e3 N/m is the
#    stiff end (E = 490 N/m / 6 %), chosen so VBD at the generator's budget holds the shirt
#    (a softer membrane did not converge: bench/bench_cloth_physics.py).
#  - edge_ke: Newton's dihedral bending stiffness, set for visible folds (not measured).
#  - contact_mu: cotton fabrics on skin measure 0.3-0.6, rising with skin hydration
#    (Gerhardt et al. 2008, friction of human skin against textiles); 0.5 holds the
#    dress by its straps, 0.3 let them slide 5 cm further.
name: cotton_jersey
density: 0.16
tri_ke: 3.0e3
tri_ka: 3.0e3
tri_kd: 1.0
edge_ke: 0.1
edge_kd: 0.01
contact_mu: 0.5
