# Eq. 1: mean squared vertex distance. Units: computed on the *normalized* offsets (per-axis
# unit variance over the training split, see garmentnet.data.representation.Normalizer), so the
# term is O(1) at initialization whatever the garment, the dataset or the representation; the
# normal terms' lambda (loss/normals*.yaml) is chosen against that scale. For the MSE in metres
# use inputs {pred: pred_vertices, target: target_vertices}.
_target_: garmentnet.losses.CompositeLoss
terms:
  mse:
    module:
      _target_: garmentnet.losses.VertexMSE
    weight: 1.0
    inputs:
      pred: pred_normalized
      target: target_normalized
