# Goal finding's open-arena stage (no pillars: the LL learns to turn) on from its CPU run, for
# MINUTES (default 6) within TRAIN_S seconds; then its own HL scored on 256 fresh worlds without
# pillars and among the task's 40 (resume.sh; evaluate writes each into the run, copied to $OUT).
# env: RUN (default experiments/work/runs/cpu-goalopen, the CPU run of config-open-finetune.json;
# carry it; where it is missing, it starts as a copy of the committed one, results/solve/cpu-goal/
# run-open), MINUTES, TRAIN_S, SCORE_S, EPISODES (default 256)
RUN=${RUN:-experiments/work/runs/cpu-goalopen}
COMMITTED=experiments/results/solve/cpu-goal/run-open
if [ ! -d "$RUN" ] && [ -d "$COMMITTED" ]; then
  mkdir -p "$(dirname "$RUN")" && cp -r "$COMMITTED" "$RUN" && echo "resuming a copy of $COMMITTED"
fi
RUN=$RUN PILLARS="0 40" LOG=goal_open source experiments/gpu/resume.sh
