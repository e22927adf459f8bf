# The masked RGB crop.
name: rgb
channels: 3
