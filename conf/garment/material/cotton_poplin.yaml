# A woven cotton poplin, the dress's fabric. SI units; names are ClothParams fields.
# Sources (order-of-magnitude values for the fabric class, not one measured fabric):
#  - density: fabric mass per unit area (ISO 3801); shirting poplin is 110-140 g/m², so
#    0.13 kg/m².
#  - tri_ke / tri_ka (Lamé mu / lambda of Newton's membrane, N/m; 2D Young's modulus
#    E = 2.7e4 N/m, Poisson 1/3): a woven cotton extends ~2-5 % at the 500 gf/cm (490 N/m)
#    maximum load of Kawabata's KES-FB1 tensile test, E ~ 1-2.5e4 N/m.
#  - edge_ke: Newton's dihedral bending stiffness, set for visible folds (not measured).
#  - contact_mu: cotton fabrics on skin measure 0.3-0.6, rising with skin hydration
#    (Gerhardt et al. 2008, friction of human skin against textiles); 0.5 holds the
#    dress by its straps, 0.3 let them slide 5 cm further.
name: cotton_poplin
density: 0.13
tri_ke: 1.0e4
tri_ka: 1.0e4
tri_kd: 1.0
edge_ke: 0.1
edge_kd: 0.01
contact_mu: 0.5
