# One figure of the paper: experiments/$FIGURE.py (e.g. latent_dim) for this call's MINUTES of
# wall clock (default 6.5, its --stop-after, of which each sweep's start gets a minute; a
# finished sweep's scoring may add one or two), resumed by the next call from
# experiments/work/$FIGURE (carry experiments/work). Its results folder
# (experiments/results/$FIGURE/, what is finished so far) comes back as results.tgz.
# env: FIGURE, MINUTES, ARGS (more flags, e.g. "--tasks cliff"), FROM (the figure's sweeps kept
# in the repository by `experiments/keep_run.py experiments/work/$FIGURE DEST`: copied to
# experiments/work/$FIGURE where a new checkout lacks it)
FIGURE=${FIGURE:?set FIGURE, e.g. FIGURE=latent_dim}
SNAPSHOT="runs $FIGURE"
if [ -n "$FROM" ] && [ ! -d "experiments/work/$FIGURE" ]; then
  mkdir -p experiments/work && cp -r "$FROM" "experiments/work/$FIGURE" && echo "from $FROM"
fi
mkdir -p "experiments/work/$FIGURE"
source experiments/gpu/common.sh
python3 "experiments/$FIGURE.py" --stop-after "${MINUTES:-6.5}" $ARGS 2>&1 | quiet \
  | tee "$OUT/$FIGURE.log" | tail -20
[ ! -d "experiments/results/$FIGURE" ] \
  || tar czf "$OUT/results.tgz" -C experiments/results "$FIGURE"
