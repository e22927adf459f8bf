# "MSE+normals": Eq. 1 minus the linear cosine term  lam * mean_i cos(N_i^P, N_i^GT)  (k = 1, e = 1).
# lam = 1 against the normalized MSE: near alignment the term adds lam*(1 - cos) per vertex, so a
# mean normal error of 1 - cos = 0.03 weighs like a normalized MSE of 0.03 (trained MSEs: 0.05-0.3).
defaults:
  - mse
  - _self_
terms:
  normals:
    module:
      _target_: garmentnet.losses.NormalTerm
      lam: 1.0
      k: 1.0
      exponent: 1
    weight: 1.0
