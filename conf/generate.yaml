# python generate.py garment=tshirt size=tiny out_dir=DIR seed=0
# Scale-out: python generate.py -m size=demo jobs=4 job='range(0,4)' hydra/launcher=joblib
defaults:
  - garment: tshirt
  - body: sampled
  - motion: cmu           # the shipped CMU library (motion=builtin: the procedural clips)
  - sim: vbd
  - render: default
  - size: demo
  - _self_

out_dir: datasets/${garment.name}-${size.name}
seed: 0
# the plan (bodies x motions x chunks) is split round-robin over `jobs`; this process runs part `job`
# (null: all of it). Each sequence is one shard, so re-running resumes where a job stopped.
jobs: 1
job: null
threads: null         # threads per job for renders and torch (null: the libraries' defaults), for many
                      # jobs on one large machine (tasks/generate.py: limit_threads)
finalize: true        # rebuild manifest.json (+ contact sheet) once this job's shards are written
contact_sheet: true
progress: true
