# Any run on from its last checkpoint (`train --resume RUN`) for MINUTES (default 6) within
# TRAIN_S seconds (default 420); then its policy scored by `evaluate` on EPISODES (default 256)
# fresh worlds within SCORE_S seconds (default 60) each: among each of PILLARS (maze tasks), or
# where PILLARS is unset, on the run's own worlds. Evaluate writes each scoring into the run;
# it is copied to $OUT. env: RUN (required; carry it in experiments/work/), MINUTES, TRAIN_S,
# SCORE_S, EPISODES, PILLARS, LOG (the training log's name in $OUT, default resume), FROM (the
# run's committed copy, `experiments/keep_run.py`'s DEST: copied to RUN where RUN is missing, as
# in a new checkout), START (train flags that begin RUN where it is missing and FROM is not
# given, split on spaces, e.g. a branch with --init-from CHECKPOINT; one train process begins
# and trains it)
source experiments/gpu/common.sh
if [ -n "$FROM" ] && [ ! -d "$RUN" ]; then
  mkdir -p "$(dirname "$RUN")" && cp -r "$FROM" "$RUN" && echo "resuming $RUN from $FROM"
fi
begin=(--resume "${RUN:?set RUN to a run directory}")
if [ -n "$START" ] && [ ! -d "$RUN" ]; then  # one process begins it and trains (no second compile)
  begin=($START --run-dir "$RUN")
fi
[ -d "$RUN" ] || [ -n "$START" ] || { echo "no run directory $RUN" >&2; exit 1; }
timeout ${TRAIN_S:-420} python3 -m pixels2legs.train "${begin[@]}" --iterations 2000 \
  --minutes ${MINUTES:-6} 2>&1 | quiet | tee "$OUT/${LOG:-resume}.log" | tail -5
[ -d "$RUN" ] || { echo "train made no run directory $RUN" >&2; exit 1; }
for P in ${PILLARS:-own}; do
  among=(); [ "$P" = own ] || among=(--pillars "$P")
  touch "$OUT/.scoring"
  timeout ${SCORE_S:-60} python3 -m pixels2legs.evaluate "$RUN" --episodes ${EPISODES:-256} \
    "${among[@]}" 2>&1 | quiet | tee "$OUT/evaluate-$P.log" | tail -12
  for f in $(find "$RUN" -maxdepth 1 -name "evaluation-*.json" -newer "$OUT/.scoring"); do
    cp "$f" "$OUT/"  # only what this scoring wrote
  done
done
