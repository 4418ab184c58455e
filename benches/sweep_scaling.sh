#!/usr/bin/env bash
# A 64-case sweep (seed Table 1 as printed, 60…186 RPM, 400 elements, each
# case to steady state) on 1 and on 2 threads: wall time of each, median of
# three, and the speed-up. Target: ≥ 1.8× on 2 threads. Run from the repository
# root on an otherwise idle machine:  bash benches/sweep_scaling.sh
set -euo pipefail
BIN=${BIN:-target/release/bitbounce}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
median_wall() {
  local threads=$1 times=()
  for i in 1 2 3; do
    local start end
    start=$(date +%s.%N)
    "$BIN" sweep configs/seed-table1.toml --quiet --threads "$threads" --vary "bit.rpm=60:186:2" \
      --set simulation.elements=400 --max-duration "40 s" --tolerance 1e-5 -o "$OUT/s$threads-$i.h5" --overwrite
    end=$(date +%s.%N)
    times+=("$(python3 -c "print($end - $start)")")
  done
  printf '%s\n' "${times[@]}" | sort -g | sed -n 2p
}
one=$(median_wall 1)
two=$(median_wall 2)
python3 -c "print(f'64 cases: 1 thread {$one:.2f} s, 2 threads {$two:.2f} s, speed-up {$one / $two:.2f}x')"
