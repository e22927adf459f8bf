# "MSE+normalsExp" (the paper's Eq. 3): Eq. 1 minus  lam * mean_i [k cos(N_i^P, N_i^GT)]^3, k = 3.
# The paper's lam = 1000 presumes its own (unstated) MSE units. Our MSE is on normalized offsets
# (O(1), see loss/mse.yaml); near alignment the cubic term changes by 3*k^3*lam*(1 - cos) =
# 81*lam*(1 - cos), so lam = 1000 would swamp the MSE by ~10^4-10^5. We keep k = 3 and the cube
# and scale lam by 1e-5 (lam = 0.01): the normal term then weighs like the linear one with
# lam ~ 0.8. Set loss.terms.normals.module.lam=1000 for the paper's literal value.
defaults:
  - mse
  - _self_
terms:
  normals:
    module:
      _target_: garmentnet.losses.NormalTerm
      lam: 0.01
      k: 3.0
      exponent: 3
    weight: 1.0
