# Both views (the two-view models fuse them; see model/twoview*.yaml).
name: front+back
num: 2
