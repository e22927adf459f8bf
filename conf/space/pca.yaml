# Regress l PCA coefficients of the normalized offsets; the basis is fitted on the training
# split only (streaming randomized SVD) and capped at the number of training samples.
name: pca
n_components: 1000
oversample: 10
power_iters: 2
