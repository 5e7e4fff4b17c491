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
snapshot() {
  tar czf "$OUT/runs.tgz.tmp" -C experiments/work runs && mv "$OUT/runs.tgz.tmp" "$OUT/runs.tgz"
  tar czf "$OUT/cache.tgz.tmp" -C experiments/work xla-cache && mv "$OUT/cache.tgz.tmp" "$OUT/cache.tgz"
} 2>/dev/null
( while sleep 30; do snapshot; done ) & SNAP=$!
finish() { kill $SNAP 2>/dev/null; snapshot; }
trap finish EXIT
quiet() { grep -v -i -E 'warp|^\s*$|it/s\]$'; }
