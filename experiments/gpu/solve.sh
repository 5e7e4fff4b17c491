# The solving config (32 directions, top 16, one episode each, step size and noise 0.02; whole
# episodes) on TASKS (default goal), seeds 0 to 2 in one program per task, MINUTES each (default
# 5 for one task); resumed by the next call; then every member scored on 256 fresh worlds.
# env: TASKS, MINUTES
source experiments/gpu/common.sh
M=${MINUTES:-5}
for T in ${TASKS:-goal}; do
  S=experiments/work/runs/solve-$T
  if [ -f $S/sweep.json ]; then
    timeout 400 python3 -m pixels2legs.sweep --resume $S --iterations 400 --minutes $M --quiet \
      2>&1 | quiet | tee $OUT/solve-$T.log
  else
    timeout 400 python3 -m pixels2legs.sweep --task $T --seeds 0 1 2 --directions 32 --top 16 \
      --episodes 1 --step-size 0.02 --noise 0.02 --iterations 400 --checkpoint-every 5 \
      --eval-episodes 256 --out $S --minutes $M --quiet 2>&1 | quiet | tee $OUT/solve-$T.log
  fi
  python3 experiments/gpu/best_member.py $S | tee $OUT/best-$T.txt
  R=$(head -1 $OUT/best-$T.txt | cut -f2)  # every member is at the same iteration
  timeout 120 python3 -m pixels2legs.sweep --resume $S --iterations $R --quiet 2>&1 | quiet \
    | tail -20 | tee $OUT/score-$T.log
  cp $S/results.md $OUT/results-$T.md 2>/dev/null
done
