# the peer baseline: brax's ARS against this trainer on the cliff, MINUTES (default 3) each
source experiments/gpu/common.sh
timeout 570 python3 experiments/brax_ars.py --minutes ${MINUTES:-3} --eval-episodes 256 2>&1 | quiet | tee $OUT/brax.log | tail -40
mkdir -p $OUT/brax_ars && cp -r experiments/results/brax_ars/* $OUT/brax_ars/ 2>/dev/null
