# The garment mask only, repeated to 3 channels (same network input shape as rgb).
name: silhouette
channels: 3
