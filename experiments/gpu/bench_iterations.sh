# iterations per minute on the cliff, one card, one call: the default population (1024
# directions x 3 episodes) on whole episodes and at the horizon curriculum's first length (1000
# steps), and the solving config's population (32 directions x 1 episode) on whole episodes
source experiments/gpu/common.sh
bench() {  # bench SECONDS NAME [BENCH ARGS...]
  local seconds=$1 name=$2; shift 2
  timeout "$seconds" python3 -m pixels2legs.bench train --train-task cliff --train-iterations 2 \
    --no-bare-physics --out "$OUT/iterations-$name" "$@" 2>&1 | quiet \
    | tee -a "$OUT/bench_iterations.log" | tail -4
}
bench 200 default --directions 1024 --train-episodes 3
bench 100 horizon1000 --directions 1024 --train-episodes 3 --train-max-steps 1000
bench 120 solving --directions 32 --train-episodes 1
