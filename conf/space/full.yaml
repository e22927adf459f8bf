# Regress all 3n (normalized) offset coordinates.
name: full
n_components: 0
