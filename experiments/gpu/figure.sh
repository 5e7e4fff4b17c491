# The paper's figures: experiments/$FIGURE.py (e.g. latent_dim), or each of $FIGURES in turn,
# for this call's MINUTES of wall clock (default 6.5, each script's --stop-after being what is
# left of them; each sweep's start gets a minute, and a finished sweep's scoring may add one or
# two). A figure that is not finished when the minutes run out stops the call; the same command
# resumes it from experiments/work/ (carry experiments/work). The results folders
# (experiments/results/<figure>/, what is finished so far) come back as results.tgz.
# env: FIGURE or FIGURES (e.g. "ll_transfer hrl_vs_flat": a later one begins in the minutes an
# earlier one leaves), MINUTES, ARGS (more flags for every script, e.g. "--tasks cliff"),
# ARGS_<figure> (more flags for that script alone, e.g. ARGS_hl_period="--task cliff"), FROM
# (FIGURE's sweeps kept elsewhere). Sweeps kept in the repository by `experiments/keep_run.py
# experiments/work/F experiments/results/F/kept` are copied to experiments/work/F where a new
# checkout lacks it: the figure resumes, and a later figure can share its settings.
FIGURES=${FIGURES:-$FIGURE}
: "${FIGURES:?set FIGURE, e.g. FIGURE=latent_dim (or FIGURES=\"ll_transfer hrl_vs_flat\")}"
began=$(date +%s)
mkdir -p experiments/work
if [ -n "$FROM" ] && [ ! -d "experiments/work/${FIGURES%% *}" ]; then
  cp -r "$FROM" "experiments/work/${FIGURES%% *}" && echo "from $FROM"
fi
for kept in experiments/results/*/kept; do
  figure=$(basename "$(dirname "$kept")")
  [ -d "experiments/work/$figure" ] || { cp -r "$kept" "experiments/work/$figure" \
    && echo "from $kept"; }
done
for figure in $FIGURES; do mkdir -p "experiments/work/$figure"; done
SNAPSHOT="runs $FIGURES"
source experiments/gpu/common.sh
for figure in $FIGURES; do
  left=$(python3 -c "print(f'{${MINUTES:-6.5} - ($(date +%s) - $began) / 60:.2f}')")
  echo "$figure: $left minutes of this call left"
  own="ARGS_$figure"
  python3 "experiments/$figure.py" --stop-after "$left" $ARGS ${!own} 2>&1 | quiet \
    | tee "$OUT/$figure.log" | tail -20
  [ "${PIPESTATUS[0]}" = 0 ] || { echo "$figure failed: the call ends"; break; }
  ! grep -q "minutes are up during" "$OUT/$figure.log" || break  # unfinished: the call ends
done
written=$(for figure in $FIGURES; do [ ! -d "experiments/results/$figure" ] || echo "$figure"; done)
[ -z "$written" ] || tar czf "$OUT/results.tgz" -C experiments/results $written
