# Sourced by every GPU call script here: the device prelude where there is one, the compilation
# cache and run directories under experiments/work/ (carry it between calls), and, when $OUT is
# set, a tarball of both written into $OUT every 30 s and at exit, so a killed call keeps its
# checkpoints.
# (skipped where the call has sourced it already: its packages are then on PYTHONPATH)
if [ -f .whl/prelude.sh ] && [[ ":$PYTHONPATH:" != *":/tmp/site:"* ]]; then
  source .whl/prelude.sh || exit 1
fi
export PIXELS2LEGS_COMPILE_CACHE=$PWD/experiments/work/xla-cache
mkdir -p "$PIXELS2LEGS_COMPILE_CACHE" experiments/work/runs
OUT=${OUT:-experiments/work/out}
mkdir -p "$OUT"
snapshot() {  # SNAPSHOT: the folders of experiments/work/ that runs.tgz holds (default runs)
  tar czf "$OUT/runs.tgz.tmp" -C experiments/work ${SNAPSHOT:-runs} \
    && mv "$OUT/runs.tgz.tmp" "$OUT/runs.tgz"
  tar czf "$OUT/cache.tgz.tmp" -C experiments/work xla-cache && mv "$OUT/cache.tgz.tmp" "$OUT/cache.tgz"
} 2>/dev/null
( while sleep 30; do snapshot; done ) & SNAP=$!
finish() { kill $SNAP 2>/dev/null; snapshot; }
trap finish EXIT
quiet() { grep --line-buffered -v -i -E 'warp|^\s*$|it/s\]$'; }
# bench_part SECONDS NAME BENCH ARGS...: one `pixels2legs.bench` process within SECONDS, its
# tables into $OUT/NAME, its output appended to $BENCH_LOG (default $OUT/bench.log)
bench_part() {
  local seconds=$1 name=$2; shift 2
  timeout "$seconds" python3 -m pixels2legs.bench "$@" --out "$OUT/$name" 2>&1 | quiet \
    | tee -a "${BENCH_LOG:-$OUT/bench.log}" | tail -12
}
# sweep_and_score DIR TAG MINUTES TRAIN_S SCORE_S [SWEEP ARGS...]: begin the sweep DIR with those
# args, or resume it, for MINUTES of training within TRAIN_S seconds; then score every member at
# the iteration they reached within SCORE_S. Logs and tables go into $OUT, their names ending TAG.
sweep_and_score() {
  local dir=$1 tag=$2 minutes=$3 train_s=$4 score_s=$5 reached f; shift 5
  local start=(--resume "$dir"); [ -f "$dir/sweep.json" ] || start=("$@" --out "$dir")
  timeout "$train_s" python3 -m pixels2legs.sweep "${start[@]}" --iterations 400 \
    --minutes "$minutes" --quiet 2>&1 | quiet | tee "$OUT/sweep$tag.log"
  python3 experiments/gpu/best_member.py "$dir" | tee "$OUT/best$tag.txt"
  reached=$(head -1 "$OUT/best$tag.txt" | cut -f2)  # every member is at the same iteration
  echo "scoring at iteration $reached"
  timeout "$score_s" python3 -m pixels2legs.sweep --resume "$dir" --iterations "$reached" --quiet \
    2>&1 | quiet | tail -20 | tee "$OUT/score$tag.log"
  for f in results.md results.csv untrained.csv sweep.png; do
    [ ! -f "$dir/$f" ] || cp "$dir/$f" "$OUT/${f%.*}$tag.${f##*.}"
  done
}
