# Every local core: one generation job per core (joblib processes)
defaults:
  - joblib
n_jobs: -1
backend: loky
