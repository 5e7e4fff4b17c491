# cliff, 64 directions (top 32), whole episodes, 3 seeds x 3 step sizes in one program; resumes,
# then scores every member and untrained seed on 256 fresh worlds (results.md).
# env: MINUTES (training wall clock this call, default 6.5)
source experiments/gpu/common.sh
sweep_and_score experiments/work/runs/cliff-sweep "" "${MINUTES:-6.5}" 520 150 \
  --task cliff --directions 64 --top 32 --seeds 0 1 2 --step-size 0.02 0.04 0.08 --noise 0.02 \
  --checkpoint-every 5 --eval-episodes 256
