# Goal finding's reward A/B: branches of one checkpoint (INIT, default the committed iteration
# 132 of results/solve/gpu-goal-keep016), alike but for the reward: `--goal-reward progress`
# (an option, w = 1) and the paper's. Each trains MINUTES (default 3) within TRAIN_S seconds
# (default 275), in the order of REWARDS (default "progress paper"); the next call resumes
# them. Training stops after the iteration that passes MINUTES, so TRAIN_S must leave one
# iteration (33 s) and about 60 s of start and compile over it, or the timeout loses the
# iterations since the last checkpoint. The branches score each perturbation on EPISODES worlds
# (default 3, ARS's default and the paper's number), where keep016 used 1: an iteration costs
# three times as much. Score them on the CPU afterwards (`evaluate` and `goal_bearing.py`, 256
# fresh worlds). env: REWARDS, MINUTES, TRAIN_S, EPISODES, INIT and TAG (another start, e.g. a
# branch's own checkpoint, and the name of the branches from it; default keep016's 132 and
# "132"), EXTRA (train flags after the branch's own, e.g. a tiny population for a local check).
# Where a new checkout lacks a branch, it resumes from its kept copy,
# results/solve/gpu-goal-REWARD-TAG/run (`keep_run.py`), or else begins again at INIT.
CHECKPOINT=${INIT:-experiments/results/solve/gpu-goal-keep016/run/checkpoints/132}
TAG=${TAG:-132}
FLAGS="--task goal --task-frame robot --finetune-ll --ll-noise-scale 0.25 --keep-ll-stats
  --ll-from experiments/results/solve/cpu-goal/run-open/checkpoints/260 --directions 4096
  --top 4096 --episodes ${EPISODES:-3} --step-size 0.16 --checkpoint-every 2
  --init-from $CHECKPOINT"
for REWARD in ${REWARDS:-progress paper}; do
  KEPT=experiments/results/solve/gpu-goal-$REWARD-$TAG/run
  [ -d "$KEPT" ] || KEPT=
  RUN=experiments/work/runs/goal-$REWARD-$TAG FROM=$KEPT LOG=$REWARD-$TAG SCORE_S=1 \
    START="$FLAGS --goal-reward $REWARD $EXTRA" MINUTES=${MINUTES:-3} \
    TRAIN_S=${TRAIN_S:-275} bash experiments/gpu/resume.sh
done
