#!/usr/bin/env bash
# Reproduces the seed paper's Figures 3a, 3b, 4a, 4b, 5a, 5b for both readings
# of Table 1 (as printed, inches; and L1, L2 in feet) into validation/paper/,
# then writes validation/paper/README.md with each claim of the paper beside
# this simulator's and the analytic numbers. Run from the repository root:
#   make figures
set -euo pipefail
BIN=${BIN:-target/release/bitbounce}
OUT=validation/paper
WORK=${WORK:-out/paper}
mkdir -p "$WORK" "$OUT"

for reading in inches feet; do
  case $reading in
    inches) config=configs/seed-table1.toml; depth="4000:14000:500 in" ;;
    feet)   config=configs/seed-table1-feet.toml; depth="4000:14000:100 ft" ;;
  esac
  # Figure 3a: amplitude against depth (drill-pipe length L1; collars fixed) at 126 RPM.
  # Figure 3b: amplitude against RPM. Each with and without the shock sub (K = 40000 lbf/in).
  for sub in "40000 lbf/in" rigid; do
    tag=$( [ "$sub" = rigid ] && echo rigid || echo k40000 )
    "$BIN" sweep "$config" --quiet --analytic --set "shock_sub.stiffness=$sub" --set simulation.elements=400 --set "simulation.output_interval=5 ms" \
      --vary "string.sections.0.length=$depth" --max-duration "120 s" --tolerance 1e-5 -o "$WORK/$reading-depth-$tag.h5" --overwrite
    "$BIN" sweep "$config" --quiet --analytic --set "shock_sub.stiffness=$sub" --set simulation.elements=400 --set "simulation.output_interval=5 ms" \
      --vary "bit.rpm=60:200:2" --max-duration "120 s" --tolerance 1e-5 -o "$WORK/$reading-rpm-$tag.h5" --overwrite
  done
  "$BIN" plot "$WORK/$reading-depth-k40000.h5" "$WORK/$reading-depth-rigid.h5" --what amplitude_top \
    --units field -o "$OUT/fig3a-$reading.png"
  "$BIN" plot "$WORK/$reading-rpm-k40000.h5" "$WORK/$reading-rpm-rigid.h5" --what amplitude_top \
    --units field -o "$OUT/fig3b-$reading.png"

  # Figures 4 and 5: bit force and acceleration against time at 126 RPM, shock sub
  # K = 40000 (a) and 20000 lbf/in (b) against no shock sub, over two seconds of steady state.
  for sub in "40000 lbf/in" "20000 lbf/in" rigid; do
    tag=$( [ "$sub" = rigid ] && echo rigid || echo "k${sub%% *}" )
    "$BIN" run "$config" --quiet --set "shock_sub.stiffness=$sub" --set "simulation.duration=40 s" \
      --set bit.rpm=126 -o "$WORK/$reading-run-$tag.h5" --overwrite
  done
  for k in 40000 20000; do
    letter=$( [ $k = 40000 ] && echo a || echo b )
    "$BIN" plot "$WORK/$reading-run-k$k.h5" "$WORK/$reading-run-rigid.h5" --what wob --from 38 --to 40 \
      --units field -o "$OUT/fig4$letter-$reading.png"
    "$BIN" plot "$WORK/$reading-run-k$k.h5" "$WORK/$reading-run-rigid.h5" --what acceleration --from 38 --to 40 \
      -o "$OUT/fig5$letter-$reading.png"
  done
done

python3 "$OUT/claims.py" "$WORK" > "$OUT/README.md"
echo "figures and $OUT/README.md written"
