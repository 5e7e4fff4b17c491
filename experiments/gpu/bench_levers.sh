# the levers of iterations per minute not yet measured on a GPU, one card, one call: the scan's
# unroll (1, 2, 4 LL steps) at the solving config's population (32 directions x 1 episode, whole
# cliff episodes), and the cliff's walkway contacts (8 foot-box pairs, the default, against 4)
# beside bare physics at 4096 envs (about 8 minutes)
source experiments/gpu/common.sh
part() {  # part SECONDS NAME BENCH ARGS...: one bench process, its tables into $OUT/NAME
  local seconds=$1 name=$2; shift 2
  timeout "$seconds" python3 -m pixels2legs.bench "$@" --out "$OUT/$name" 2>&1 | quiet \
    | tee -a "$OUT/bench_levers.log" | tail -6
}
part 300 unroll train --train-task cliff --directions 32 --train-episodes 1 --unroll 1 2 4 \
  --train-iterations 4 --no-bare-physics
for pairs in 8 4; do
  part 100 contacts$pairs physics worlds --task cliff --batch 4096 --worlds-batch 4096 \
    --steps 300 --repeats 2 --setting contact_pairs=$pairs
done
