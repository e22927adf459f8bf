#!/usr/bin/env bash
# `make reproduce`: Tables 1 and 2 of DeepGarment on generated data, on a random and a
# sequence-level split -> docs/results.md, docs/results/*.csv and docs/results/figures/.
#
#   bash scripts/reproduce.sh [STAGE ...]     stages: generate train evaluate sensitivity report
#                                             (default: all)
#   SIZE=repro  (default) 2-core CPU: the two datasets on the shipped CMU clips; every T-shirt
#               and dress row with SEEDS (1,2,3) on the random split, the main rows with SEEDS and
#               the others with the first on the sequence split; the ablation rows with the compact
#               head (HEAD=compact) beside the paper's flatten t1_gfg_full; two training processes
#               of one thread (TRAIN_JOBS=2; 1: one after the other). The page states the stage times
#   SIZE=paper  the paper's scale on a GPU: TRAINER=gpu, 100 epochs, HEAD=flatten (generate on a
#               cluster first: see conf/size/paper.yaml; DATA_JOBS only sets the local processes)
#   FILES=[A.bvh,B.amc]  extra BVH / AMC files played beside the shipped CMU clips (default: none)
#   DRAWS=3     three renders per simulated frame (datasets/*-d3; the -d3 sets are re-rendered
#               from the one-render sets when those exist); about 3x the training time
#   Any setting other than the default writes the same page layout to docs/results-<what
#   differs>/ (docs/results-3-renders, docs/results-paper-scale, docs/results-flatten-head, ...).
#
# Every stage skips work already done (a dataset with a manifest, a table with a done marker, a
# run with a finished summary of the same config), so an interrupted run continues where it
# stopped, losing only the run it was in.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
SIZE=${SIZE:-repro}
DATA_JOBS=${DATA_JOBS:-2}
# threads per job for renders and torch (conf/generate.yaml: threads; null: the libraries' own).
# On the 2-core CPU, 2 jobs of 1 thread made a sequence in 41 s each, of the default 2 in 35 s
THREADS=${THREADS:-null}
# DRAWS renders per simulated frame (render.draws). On the 2-core CPU the 3 h budget allows ~300
# optimizer steps per row, where three renders buy nothing over one and cost ~20 min of rendering;
# with the steps to use them (a GPU: DRAWS=3 TRAINER=gpu) they do (docs/performance.md)
DRAWS=${DRAWS:-1}
SUFFIX=$([ "$DRAWS" -gt 1 ] && echo "-d$DRAWS" || true)
OUT=${OUT:-logs/reproduce/$SIZE$SUFFIX}
# the canonical page is docs/results.md (SIZE=repro, one render, the size's own head); any other
# setting writes the same layout to docs/results-<what differs>/ (e.g. docs/results-3-renders)
DEFAULT_HEAD=$([ "$SIZE" = paper ] && echo flatten || echo compact)
HEAD=${HEAD:-$DEFAULT_HEAD}
differs=()
[ "$SIZE" != repro ] && differs+=("$SIZE-scale")
[ "$DRAWS" -gt 1 ] && differs+=("$DRAWS-renders")
[ "$HEAD" != "$DEFAULT_HEAD" ] && differs+=("$HEAD-head")
where=""  # (no `x=$(false)` here: set -e would end the script without a word)
if [ ${#differs[@]} -gt 0 ]; then where="/results-$(IFS=-; echo "${differs[*]}")"; fi
DOCS=${DOCS:-docs$where}
TSHIRT=${TSHIRT:-datasets/tshirt-$SIZE$SUFFIX}  # the two datasets (bench/bench_generate_repro.py: elsewhere)
DRESS=${DRESS:-datasets/dress-$SIZE$SUFFIX}
case "$SIZE" in
  # 5 / 10 epochs: ~700 / ~460 optimizer steps a run, what 3 h on 2 cores allows for 62 runs
  # (the page's learning curves show where they stop)
  repro) TRAINER=${TRAINER:-cpu}; EPOCHS_TSHIRT=${EPOCHS_TSHIRT:-5}; EPOCHS_DRESS=${EPOCHS_DRESS:-10} ;;
  paper) TRAINER=${TRAINER:-gpu}; EPOCHS_TSHIRT=${EPOCHS_TSHIRT:-100}; EPOCHS_DRESS=${EPOCHS_DRESS:-100} ;;
  *) echo "SIZE=$SIZE: must be repro or paper" >&2; exit 2 ;;
esac
TRAIN_JOBS=${TRAIN_JOBS:-2}
# the sequence split holds out this fraction of the frames as whole sequences: 0.2 tests ~46
# T-shirt and ~15 dress sequences of the repro sets (0.1, the random split's, only 23 and 8)
SEQUENCE_TEST_FRACTION=${SEQUENCE_TEST_FRACTION:-0.2}
STANCES=datasets/tshirt-$SIZE-stances$SUFFIX
STAGES=("$@"); [ ${#STAGES[@]} -eq 0 ] && STAGES=(generate train evaluate sensitivity report)
SPLITS=(random sequence)
stamp() { echo "[$(date -u +%H:%M:%S)] $*"; }

generate() {  # garment out_dir size [overrides...]
  local garment=$1 out=$2 size=$3; shift 3
  if [ -f "$out/manifest.json" ]; then stamp "$out exists"; return; fi
  local one=${out%"$SUFFIX"}  # DRAWS>1 with the one-render set at hand: render it again, no simulation
  if [ -n "$SUFFIX" ] && [ -f "$one/manifest.json" ]; then
    stamp "re-rendering $one with $DRAWS renders per frame -> $out"
    $PY -m garmentnet.synth.rerender "$one" "$out" --draws "$DRAWS"; return
  fi
  local files=${FILES:-[]} dir="$OUT/generate/$garment"
  stamp "generating $out ($DATA_JOBS jobs, threads=$THREADS; logs in $dir)"
  DATA_JOBS=$DATA_JOBS THREADS=$THREADS PY=$PY bash scripts/generate_jobs.sh "$garment" "$out" "$size" "$dir" \
    "motion.files=$files" render.draws="$DRAWS" "$@"
  stamp "$out done"
}

# HEAD: the full-space head of the ablation rows. compact (the 2-core CPU default): every
# full-space row with the low-rank head (~7x the flatten head's training speed on a CPU,
# bench/results/train.json), plus t1_gfg_full with the paper's flatten head as the paper-faithful
# row; flatten: every row as the paper trains it (a GPU). The PCA rows keep their own head.
# SEEDS: the training seeds of every row on the random split and of the main rows (t1_gfg_full,
# t2_gfg_full) on the sequence split; the other sequence-split rows train with the first.
# data.seed (the split) stays 42 in every run, so all seeds see the same test samples
SEEDS=${SEEDS:-1,2,3}
FLATTEN_SEEDS=${FLATTEN_SEEDS:-1}  # the flatten t1_gfg_full beside the compact rows (HEAD=compact)
MAIN_HEAD=$([ "$HEAD" = compact ] && echo lowrank || echo flatten)  # the main row's checkpoint: sensitivity
# gradients clipped at 1: at a short one-cycle warm-up the compact main row collapsed to the blind
# prediction once (docs/performance.md, bench/bench_repro_lr.py)
COMPACT=(model.head=lowrank ++model.rank=256 model.dropout=0.2 ++model.channels_last=true
  ++trainer.gradient_clip_val=1.0)

sweep() {  # dir root split epochs overrides... : one Hydra multirun, each run in <experiment>_<head>_s<seed>
  local dir=$1 root=$2 split=$3 epochs=$4 fraction=0.1; shift 4
  [ "$split" = sequence ] && fraction=$SEQUENCE_TEST_FRACTION
  $PY train.py -m "$@" data.root="$root" data.split="$split" data.test_fraction="$fraction" \
    data.seed=42 trainer="$TRAINER" trainer.max_epochs="$epochs" \
    trainer.enable_progress_bar=false callbacks=best_weights media_every_n_epochs=4 \
    skip_finished=true hydra.sweep.dir="$dir" 'hydra.sweep.subdir=${experiment_name}_${model.head}_s${seed}'
}

train_table() {  # split table dataset epochs
  local split=$1 table=$2 root=$3 epochs=$4 dir="$OUT/train/$1/$2"
  if [ -f "$dir/.done" ]; then stamp "$dir done"; return; fi
  local seeds=$SEEDS first=${SEEDS%%,*}
  [ "$split" = sequence ] && seeds=$first
  stamp "training $table on the $split split (HEAD=$HEAD, seeds $seeds) -> $dir"
  # (each sweep checked by hand: set -e does not reach into a function called as `f || ...`)
  local blend=conf/experiment/${table}_gfb_full_blend.yaml  # this project's GfB variant: no conclusion compares it
  local base=("experiment=glob(${table}_*,exclude=[${table}_gfg_full_compact,${table}_gfb_full_blend])")
  local head=()
  if [ "$HEAD" = compact ]; then
    head=("${COMPACT[@]}")
    base=("experiment=glob(${table}_*,exclude=[${table}_gfg_pca,${table}_gfg_full_compact,${table}_gfb_full_blend])")
  fi
  sweep "$dir" "$root" "$split" "$epochs" "seed=$seeds" "${head[@]}" "${base[@]}" || return 1
  if [ "$HEAD" = compact ]; then  # the PCA row keeps its own head
    sweep "$dir" "$root" "$split" "$epochs" "experiment=${table}_gfg_pca" "seed=$seeds" || return 1
  fi
  if [ -f "$blend" ]; then
    sweep "$dir" "$root" "$split" "$epochs" "experiment=${table}_gfb_full_blend" "seed=$first" "${head[@]}" || return 1
  fi
  if [ "$HEAD" = compact ] && [ "$table" = t1 ] && [ "$split" = random ]; then
    # the paper-faithful row beside the compact ones: the flatten head (the compact-head conclusion)
    sweep "$dir" "$root" "$split" "$epochs" experiment=t1_gfg_full "seed=$FLATTEN_SEEDS" || return 1
  fi
  if [ "$split" = sequence ] && [ "$seeds" != "$SEEDS" ]; then  # the main row's other seeds
    sweep "$dir" "$root" "$split" "$epochs" "experiment=${table}_gfg_full" "seed=${SEEDS#*,}" "${head[@]}" || return 1
  fi
  touch "$dir/.done"
}

mkdir -p "$OUT"
for stage in "${STAGES[@]}"; do
  started=$(date +%s)
  case "$stage" in
    generate)
      generate tshirt "$TSHIRT" "$SIZE"
      generate dress "$DRESS" "${SIZE}_dress"
      # both sets' frames, sequences, bodies and wall time (the union of their jobs' runs)
      $PY -c 'import sys; from garmentnet.data.generation import write_summary as w; w(sys.argv[2:], sys.argv[1])' \
        "$OUT/generate/summary.json" "$TSHIRT" "$DRESS" ;;
    train)
      # two workers of one thread, balanced by measured cost: the random split's T-shirt table
      # (every row x SEEDS) on one; the sequence split's T-shirt table and both dress tables
      # (a third of the frames) on the other. TRAIN_JOBS=1: one after the other
      plan_a=("random t1 $TSHIRT $EPOCHS_TSHIRT")
      plan_b=("sequence t1 $TSHIRT $EPOCHS_TSHIRT" "random t2 $DRESS $EPOCHS_DRESS" "sequence t2 $DRESS $EPOCHS_DRESS")
      mkdir -p "$OUT"
      run_plan() { for item in "$@"; do train_table $item || return 1; done; }
      # TRAIN_PLAN=a or b: one worker's share alone (e.g. a start on the T-shirt tables while the
      # dress set is still generating); the stage's line in stages.tsv then covers that share
      if [ "${TRAIN_PLAN:-}" = a ] || [ "${TRAIN_PLAN:-}" = b ]; then
        export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
        if [ "$TRAIN_PLAN" = a ]; then run_plan "${plan_a[@]}"; else run_plan "${plan_b[@]}"; fi
      elif [ "$TRAIN_JOBS" -ge 2 ]; then
        ( export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1; run_plan "${plan_a[@]}" ) > "$OUT/train-a.log" 2>&1 &
        pid_a=$!
        ( export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1; run_plan "${plan_b[@]}" ) > "$OUT/train-b.log" 2>&1 &
        pid_b=$!
        wait "$pid_a" || { echo "training failed: see $OUT/train-a.log" >&2; exit 1; }
        wait "$pid_b" || { echo "training failed: see $OUT/train-b.log" >&2; exit 1; }
      else
        run_plan "${plan_a[@]}" "${plan_b[@]}"
      fi
      stamp "training done" ;;
    evaluate)  # the two splits side by side, one thread each; latency timed in torch (no ONNX
      # export per checkpoint: bench/bench_predict.py times what predict.py runs)
      pids=()
      for split in "${SPLITS[@]}"; do
        stamp "evaluating the $split split"
        OMP_NUM_THREADS=1 $PY evaluate.py "ckpt_glob=$OUT/train/$split/**/best.ckpt" \
          out_dir="$OUT/eval/$split" samples=4 runtime=torch timing_runs=5 > "$OUT/evaluate-$split.log" 2>&1 &
        pids+=($!)
      done
      for i in "${!pids[@]}"; do
        wait "${pids[$i]}" || { echo "evaluation failed: see $OUT/evaluate-${SPLITS[$i]}.log" >&2; exit 1; }
      done ;;
    sensitivity)  # one body, arms down and raised 45 degrees: does t1_gfg_full follow the arms?
      generate tshirt "$STANCES" "$SIZE" body.num_bodies=1 motion=builtin \
        "motion.names=[arms_down,arms_raised]" motion.per_body=null motion.max_frames=4
      $PY -m garmentnet.eval.sensitivity --data "$STANCES" --out "$OUT/sensitivity" \
        --ckpt "$OUT/train/random/t1/t1_gfg_full_${MAIN_HEAD}_s${SEEDS%%,*}/checkpoints/best.ckpt" ;;
    report)
      stamp "writing $DOCS/results.md"
      # what this run was, for the page's setup section (stage times: $OUT/stages.tsv)
      SIZE=$SIZE DRAWS=$DRAWS HEAD=$HEAD SEEDS=$SEEDS FLATTEN_SEEDS=$FLATTEN_SEEDS TRAINER=$TRAINER \
      TRAIN_JOBS=$TRAIN_JOBS EPOCHS_TSHIRT=$EPOCHS_TSHIRT EPOCHS_DRESS=$EPOCHS_DRESS \
      SEQUENCE_TEST_FRACTION=$SEQUENCE_TEST_FRACTION TSHIRT=$TSHIRT DRESS=$DRESS \
        $PY -m garmentnet.eval.report_run "$OUT/settings.json"
      $PY -m garmentnet.eval.report --eval-dir "$OUT/eval" --docs "$DOCS" --size "$SIZE" \
        --run-dir "$OUT" \
        --train-dir "$OUT/train" --sensitivity "$OUT/sensitivity/sensitivity.json" \
        --recipe bench/results/recipe.json --data-recipe bench/results/data_recipe.json \
        --epochs "tshirt=$EPOCHS_TSHIRT,dress=$EPOCHS_DRESS,batch=32" ;;
    *) echo "stage $stage: must be one of generate train evaluate sensitivity report" >&2; exit 2 ;;
  esac
  # each stage's wall time, for the page (a stage that skipped finished work records its seconds too)
  printf '%s\t%s\t%s\t%s\n' "$stage" "$started" "$(date +%s)" "$(hostname)" >> "$OUT/stages.tsv"
done
stamp "done"
