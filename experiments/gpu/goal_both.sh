# Two goal-finding runs side by side on one GPU (each is bound by its LL steps' latency, so they
# share the card at little cost to each): goal_open.sh (the open-arena stage, resumed) and the
# stage among the task's 40 pillars from the open-arena LL (solve.sh, three seeds, the LL
# fine-tuned). Each writes into its own folder of $OUT (open/, pillars/).
# env: MINUTES (default 5.5), TRAIN_S (default 400), LL (default the committed open-arena run's
# checkpoint 220)
[ -f .whl/prelude.sh ] && source .whl/prelude.sh
export XLA_PYTHON_CLIENT_MEM_FRACTION=0.4
OUT=${OUT:-experiments/work/out}
LL=${LL:-experiments/results/solve/cpu-goal/run-open/checkpoints/220}
mkdir -p "$OUT/open" "$OUT/pillars"
OUT=$OUT/open MINUTES=${MINUTES:-5.5} TRAIN_S=${TRAIN_S:-400} SCORE_S=75 \
  bash experiments/gpu/goal_open.sh > "$OUT/open/call.log" 2>&1 &
OUT=$OUT/pillars TASKS=goal SUFFIX=-pillars MINUTES=${MINUTES:-5.5} TRAIN_S=${TRAIN_S:-400} \
  SCORE_S=150 EXTRA="--task-frame robot --ll-from $LL --finetune-ll --hl-start free-space" \
  bash experiments/gpu/solve.sh > "$OUT/pillars/call.log" 2>&1 &
wait
tail -8 "$OUT/open/call.log" "$OUT/pillars/call.log"
