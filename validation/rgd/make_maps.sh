#!/usr/bin/env bash
# The RGD regime maps of configs/rgd-vertical.toml (issue 19 item 4): a WOB x RPM
# sweep (19 x 11 cases of 120 s, each kicked by bit.rgd.initial_kick = 1 cm/s so
# that a linearly unstable steady state leaves it within the run) drawn as
# heat maps of the bit-bounce fraction, the stick fraction and the MSE, with the
# linear stability boundary of `bitbounce stability` over them
# (validation/rgd/boundary.py), and the bounce map again in the 2007 paper's
# groups (omega0 t_*, delta0 = d0/L_*; `plot --dimensionless`). Run from the
# repository root: make figures (about a minute of CPU on this string).
set -euo pipefail
BIN=${BIN:-target/release/bitbounce}
OUT=validation/rgd
WORK=${WORK:-out/rgd}
CONFIG=configs/rgd-vertical.toml
mkdir -p "$WORK" "$OUT"

python3 "$OUT/boundary.py" "$BIN" "$CONFIG" \
  30:240:10 40,50,60,70,80,90,100,110,120,130,140,150,160,170,180,190,200,210,220,230,240,250,260 \
  40:280:10 40,50,60,70,80,90,100,110,120,130,140,150,160,170,180,190,200,210,220 "$WORK/boundary.csv"
# Cases whose bit turns back by more than a blade spacing stop (the law's
# history ends there) and are grey cells; the sweep then exits 1 after writing
# the table. Anything else (exit 2: bad input) stops the script.
status=0
"$BIN" sweep "$CONFIG" --quiet --set "bit.rgd.initial_kick=1 cm/s" \
  --vary bit.rpm=40:220:10 --vary "bit.wob=60:260:20 kN" --max-duration "120 s" -o "$WORK/map.h5" --overwrite \
  || status=$?
if [ "$status" != 0 ]; then
  [ "$status" = 1 ] && [ -f "$WORK/map.h5" ] || exit "$status"
  echo "make_maps: some cases failed (grey cells in the maps; the reasons above)" >&2
fi

boundary=(--boundary "$WORK/boundary.csv" --boundary-label "linear stability boundary (bitbounce stability)")
"$BIN" plot "$WORK/map.h5" --what bit_bounce_fraction "${boundary[@]}" -o "$OUT/map-bounce.png"
"$BIN" plot "$WORK/map.h5" --what stick_fraction "${boundary[@]}" -o "$OUT/map-stick.png"
"$BIN" plot "$WORK/map.h5" --what mse "${boundary[@]}" -o "$OUT/map-mse.png"
"$BIN" plot "$WORK/map.h5" --what bit_bounce_fraction --dimensionless "${boundary[@]}" -o "$OUT/map-bounce-dimensionless.png"
echo "RGD maps written to $OUT/map-*.png"
