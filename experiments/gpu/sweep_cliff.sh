# cliff, 64 directions (top 32), whole episodes, 3 seeds x 3 step sizes in one program; resumes,
# then scores every member and untrained seed on 256 fresh worlds (results.md).
# env: MINUTES (training wall clock this call, default 6.5)
source experiments/gpu/common.sh
S=experiments/work/runs/cliff-sweep
M=${MINUTES:-6.5}
if [ -f $S/sweep.json ]; then
  timeout 520 python3 -m pixels2legs.sweep --resume $S --iterations 400 --minutes $M --quiet 2>&1 | quiet | tee $OUT/sweep.log
else
  timeout 520 python3 -m pixels2legs.sweep --task cliff --directions 64 --top 32 --seeds 0 1 2 \
    --step-size 0.02 0.04 0.08 --noise 0.02 --iterations 400 --checkpoint-every 5 \
    --eval-episodes 256 --out $S --minutes $M --quiet 2>&1 | quiet | tee $OUT/sweep.log
fi
python3 experiments/gpu/best_member.py $S | tee $OUT/best.txt
R=$(head -1 $OUT/best.txt | cut -f2)  # every member is at the same iteration
echo "scoring at iteration $R"
timeout 150 python3 -m pixels2legs.sweep --resume $S --iterations $R --quiet 2>&1 | quiet | tail -20 | tee $OUT/score.log
cp $S/results.md $S/results.csv $S/untrained.csv $S/sweep.png $OUT/ 2>/dev/null
