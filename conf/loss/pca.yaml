# Eq. 2: L1 on the PCA coefficients weighted by the components' explained-variance ratios
# (use with space=pca; the ratios come from the PCA basis stored in the model).
_target_: garmentnet.losses.CompositeLoss
terms:
  pca:
    module:
      _target_: garmentnet.losses.WeightedPCAL1
    weight: 1.0
    inputs:
      pred: pred_coeffs
      target: target_coeffs
      weights: pca_weights
