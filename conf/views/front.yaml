name: front
num: 1
