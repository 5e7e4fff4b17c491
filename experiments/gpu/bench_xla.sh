# iteration time with XLA command buffers over the loops against plain XLA, one call, one card
source experiments/gpu/common.sh
bench_part ${BENCH_S:-230} bench train --train-task cliff --directions ${DIRS:-1024 64} \
  --train-max-steps 1000 --train-iterations 2 --xla xla loop-graphs-all --no-bare-physics
