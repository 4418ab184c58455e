#!/usr/bin/env bash
# The sweep on a real Slurm (issue 16), run by `make test`: a one-node cluster
# on this machine (cluster.sh), a 16-case lift-off sweep written with
# `sweep --slurm 4 --submit` (a 4-task array and its afterok merge job), and
# the merged file compared dataset by dataset, by h5py (validation/compare.py), with the
# same sweep run here without Slurm. The daemons are stopped by their pids
# whatever happens (trap). Needs no standard input; runs as root in CI.
#   BIN=target/release/bitbounce bash validation/slurm/sweep_test.sh
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin=$(realpath "${BIN:-$repo/target/release/bitbounce}")
work=$(mktemp -d "${TMPDIR:-/tmp}/bitbounce-slurm.XXXXXX")
cluster=$work/cluster
bound=${SLURM_TEST_BOUND:-150} # s to wait for both jobs; they take ~15 s here

finish() {
  rc=$?
  bash "$here/cluster.sh" stop "$cluster" || true
  if [ "$rc" -ne 0 ]; then
    echo "slurm sweep test FAILED (exit $rc); logs:" >&2
    for log in "$cluster"/log/*.log "$work"/run/sweep.logs/*.log; do
      [ -f "$log" ] && { echo "== $log" >&2; tail -n 20 "$log" >&2; }
    done
    echo "files kept in $work" >&2
  else
    rm -rf "$work"
  fi
  exit "$rc"
}
trap finish EXIT
trap 'exit 130' INT TERM

# 4 RPM × 4 WOB, unilateral: per-case columns and the whole-sweep onset grid.
sweep=(sweep "$repo/configs/seed-table1-feet.toml"
  --vary bit.rpm=80:140:20 --vary "bit.wob=60 kN,120 kN,240 kN,300 kN"
  --set bit.contact=unilateral --set "bit.rock_stiffness=1e10 N/m" --set "bit.mass=100 kg"
  --set simulation.elements=100 --max-duration "2 s")

eval "$(bash "$here/cluster.sh" start "$cluster")"
echo "slurm: $(sinfo -h -o '%N %c CPUs %T')"

"$bin" "${sweep[@]}" --quiet -o "$work/single.h5" </dev/null
mkdir -p "$work/run"
"$bin" "${sweep[@]}" --slurm 4 --time 5 --submit -o "$work/run/sweep.h5" </dev/null | tee "$work/submit.txt"
read -r array merge < <(sed -n 's/^submitted: *array job \([0-9]*\) and merge job \([0-9]*\).*/\1 \2/p' "$work/submit.txt")
[ -n "${merge:-}" ] || { echo "no job ids in the output of --submit" >&2; exit 1; }

start=$SECONDS
while [ -n "$(squeue -h -j "$array,$merge" -o %i 2>/dev/null)" ]; do
  if (( SECONDS - start > bound )); then
    echo "jobs $array and $merge still queued or running after ${bound} s:" >&2
    squeue >&2 || true
    scancel "$array" "$merge" || true
    exit 1
  fi
  sleep 0.5
done
echo "array job $array and merge job $merge done in $(( SECONDS - start )) s"

shards=("$work"/run/sweep.shard-*.h5)
[ "${#shards[@]}" -eq 4 ] || { echo "expected 4 shard files, found ${#shards[@]}" >&2; exit 1; }
logs=$(ls "$work"/run/sweep.logs/ | sort | tr '\n' ' ')
echo "logs: $logs"
[ "$(ls "$work"/run/sweep.logs/shard-*.log | wc -l)" -eq 4 ] && ls "$work"/run/sweep.logs/merge-"$merge".log >/dev/null
[ -f "$work/run/sweep.h5" ] || { echo "the merge job wrote no $work/run/sweep.h5" >&2; exit 1; }
# `threads` records how each was run (the single sweep on both cores, each
# array task on one), not what it computed.
python3 "$here/../compare.py" "$work/single.h5" "$work/run/sweep.h5" --ignore threads
# All shards present: --missing lists none.
[ -z "$("$bin" merge --missing "${shards[@]}" 2>/dev/null)" ]
echo "slurm sweep test passed"
