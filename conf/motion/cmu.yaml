# motions: the shipped CMU library (72 clips of 10 subjects, src/garmentnet/synth/motion/cmu_data/)
# every clip:                motion=cmu
# some clips (quoted ids):   motion=cmu 'motion.names=["07_01","09_01","05_02"]'
# some categories:           motion=cmu 'motion.categories=[walk,dance]'
# categories: walk run jump turn dance fight reach sport everyday sit (clips.tsv lists the clips)
source: cmu
names: null                  # CMU clip ids ("07_01", quoted: YAML reads 16_01 as 1601); null: all
categories: []               # with names null: only the clips of these categories
files: []                    # extra BVH / AMC files appended to those motions
fps: 30
max_frames: null             # frames per sequence (null: the whole motion)
chunk_frames: 120            # long motions are cut into sequences of this many frames
per_body: null               # clips per body, each from a seeded start frame (null: every clip on every body)
