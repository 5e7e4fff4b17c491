# iteration time under XLA option sets (SETS, default: command buffers over the loops against
# plain XLA; e.g. SETS="xla no-autotune"), one call, one card
source experiments/gpu/common.sh
bench_part ${BENCH_S:-230} bench train --train-task cliff --directions ${DIRS:-1024 64} \
  --train-max-steps 1000 --train-iterations 2 --xla ${SETS:-xla loop-graphs-all} --no-bare-physics
