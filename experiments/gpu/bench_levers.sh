# the levers of iterations per minute not yet measured on a GPU, one card, one call: the scan's
# unroll (1, 2, 4 LL steps) at the solving config's population (32 directions x 1 episode, whole
# cliff episodes), and the cliff's walkway contacts (8 foot-box pairs, the default, against 4)
# beside bare physics at 4096 envs (about 8 minutes)
source experiments/gpu/common.sh
BENCH_LOG=$OUT/bench_levers.log
bench_part 300 unroll train --train-task cliff --directions 32 --train-episodes 1 --unroll 1 2 4 \
  --train-iterations 4 --no-bare-physics
for pairs in 8 4; do
  bench_part 100 contacts$pairs physics worlds --task cliff --batch 4096 --worlds-batch 4096 \
    --steps 300 --repeats 2 --setting contact_pairs=$pairs
done
