# iterations per minute on the cliff, one card, one call: the default population (1024
# directions x 3 episodes) on whole episodes and at the horizon curriculum's first length (1000
# steps), and the solving config's population (32 directions x 1 episode) on whole episodes
source experiments/gpu/common.sh
BENCH_LOG=$OUT/bench_iterations.log
TRAIN=(train --train-task cliff --train-iterations 2 --no-bare-physics)
bench_part 200 iterations-default "${TRAIN[@]}" --directions 1024 --train-episodes 3
bench_part 100 iterations-horizon1000 "${TRAIN[@]}" --directions 1024 --train-episodes 3 \
  --train-max-steps 1000
bench_part 120 iterations-solving "${TRAIN[@]}" --directions 32 --train-episodes 1
