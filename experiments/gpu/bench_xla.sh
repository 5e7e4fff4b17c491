# iteration time with XLA command buffers over the loops against plain XLA, one call, one card
source experiments/gpu/common.sh
timeout ${BENCH_S:-230} python3 -m pixels2legs.bench train --train-task cliff --directions ${DIRS:-1024 64} \
  --train-max-steps 1000 --train-iterations 2 --xla xla loop-graphs-all --no-bare-physics \
  --out $OUT/bench 2>&1 | quiet | tee $OUT/bench.log | tail -30
