# After a GPU call, here: the files it sent back unpacked into this checkout (runs.tgz and
# cache.tgz into experiments/work/, results.tgz into experiments/results/), then each figure
# whose sweeps came back kept in the repository (`keep_run.py experiments/work/F
# experiments/results/F/kept`), so that a new checkout resumes it.
#   bash experiments/gpu/unpack.sh FILES_AT    (FILES_AT: the run reply's files_at)
at=${1:?usage: bash experiments/gpu/unpack.sh FILES_AT, the folder of the run reply files_at}
[ -d "$at" ] || { echo "unpack: $at is not a folder; give the run reply's files_at"; exit 2; }
mkdir -p experiments/work experiments/results
for tarball in runs cache; do
  [ ! -f "$at/$tarball.tgz" ] || tar xzf "$at/$tarball.tgz" -C experiments/work || exit 1
done
[ ! -f "$at/results.tgz" ] || tar xzf "$at/results.tgz" -C experiments/results || exit 1
[ -f "$at/runs.tgz" ] || exit 0
for figure in $(tar tzf "$at/runs.tgz" | cut -d/ -f1 | sort -u); do
  [ -f "experiments/$figure.py" ] || continue  # runs/ and the like: no figure's sweeps
  [ -n "$(find "experiments/work/$figure" -name config.json -print -quit)" ] || continue
  python3 experiments/keep_run.py "experiments/work/$figure" "experiments/results/$figure/kept" \
    || exit 1
done
