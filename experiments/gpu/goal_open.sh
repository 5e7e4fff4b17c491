# Goal finding's open-arena stage (no pillars: the LL learns to turn) on from its CPU run, for
# MINUTES (default 6) within TRAIN_S seconds; then its own HL scored on 256 fresh worlds without
# pillars and among the task's 40 (evaluate writes each into the run, copied to $OUT).
# env: RUN (default experiments/work/runs/cpu-goalopen, the CPU run of config-open-finetune.json;
# carry it; where it is missing, it starts as a copy of the committed one, results/solve/cpu-goal/
# run-open), MINUTES, TRAIN_S, SCORE_S, EPISODES (default 256)
source experiments/gpu/common.sh
RUN=${RUN:-experiments/work/runs/cpu-goalopen}
COMMITTED=experiments/results/solve/cpu-goal/run-open
if [ ! -d "$RUN" ] && [ -d "$COMMITTED" ]; then
  mkdir -p "$(dirname "$RUN")" && cp -r "$COMMITTED" "$RUN" && echo "resuming a copy of $COMMITTED"
fi
timeout ${TRAIN_S:-420} python3 -m pixels2legs.train --resume "$RUN" --iterations 2000 \
  --minutes ${MINUTES:-6} 2>&1 | quiet | tee $OUT/goal_open.log | tail -5
for P in 0 40; do
  touch "$OUT/.scoring"
  timeout ${SCORE_S:-60} python3 -m pixels2legs.evaluate "$RUN" --episodes ${EPISODES:-256} --pillars $P \
    2>&1 | quiet | tee $OUT/evaluate-pillars$P.log | tail -12
  for f in $(find "$RUN" -maxdepth 1 -name "evaluation-*-pillars$P.json" -newer "$OUT/.scoring"); do
    cp "$f" "$OUT/"  # only what this scoring wrote
  done
done
