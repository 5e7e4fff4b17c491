# The solving config (32 directions, top 16, one episode each, step size and noise 0.02; whole
# episodes) on TASKS (default goal), seeds 0 to 2 in one program per task, MINUTES each (default
# 5 for one task); resumed by the next call; then every member scored on 256 fresh worlds.
# env: TASKS, MINUTES, TRAIN_S and SCORE_S (the seconds allowed to training and scoring), EXTRA
# (more sweep flags, quoted as in a shell, e.g. '--variant "keep=--keep-ll-stats --hl-memory"')
# and SUFFIX (added to the run directory's name)
source experiments/gpu/common.sh
eval "extra=(${EXTRA:-})" 2>/dev/null \
  || { echo "EXTRA does not parse as shell words (close its quotes): $EXTRA"; exit 2; }
for T in ${TASKS:-goal}; do
  sweep_and_score experiments/work/runs/solve-$T$SUFFIX "-$T$SUFFIX" "${MINUTES:-5}" \
    "${TRAIN_S:-400}" "${SCORE_S:-120}" \
    --task $T --seeds 0 1 2 --directions 32 --top 16 --episodes 1 --step-size 0.02 \
    --noise 0.02 --checkpoint-every 5 --eval-episodes 256 "${extra[@]}"
done
