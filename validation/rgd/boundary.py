#!/usr/bin/env python3
"""The linear stability boundary of an RGD config in the WOB x RPM plane, as
a CSV file for `bitbounce plot --boundary`.

Two passes over the plane, so that both steep and flat parts of the boundary
are sampled: for each WOB of a list, `bitbounce stability CONFIG --set
bit.wob=W --vary bit.rpm=SPEC --json` gives every critical RPM along the RPM
range; for each RPM of a list, `--set bit.rpm=R --vary bit.wob=SPEC` every
critical WOB (the sign changes of the rightmost root's growth rate, bisected
to 2^-40 of a step). In each pass a critical value continues the piece of
the curve whose point on the previous list entry is nearest it, within
12 rpm or 25 kN; any other starts a new piece (a blank line between pieces),
so no two unrelated points are joined.

usage: boundary.py BIN CONFIG RPM_SPEC WOB_LIST_KN WOB_SPEC_KN RPM_LIST OUT.csv
  e.g. boundary.py target/release/bitbounce configs/rgd-vertical.toml \
       30:240:10 60,100,140 40:260:10 60,120,180 out/boundary.csv
"""
import json
import subprocess
import sys


def critical(binary, config, fixed, varied):
    out = subprocess.run(
        [binary, "stability", config, "--set", fixed, "--vary", varied, "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return sorted(c["value"] for c in json.loads(out)["critical"])


def pieces(rows, tolerance):
    """rows: (fixed value, sorted critical values) in order of the fixed value
    -> lists of (fixed, critical): each critical value continues the piece
    whose last point, on the previous row, is nearest it within `tolerance`
    (each piece taken once a row); any other starts a new piece."""
    done, open_pieces = [], []
    for fixed, values in rows:
        taken, next_open = set(), []
        for value in values:
            near = [(abs(p[-1][1] - value), i) for i, p in enumerate(open_pieces)
                    if i not in taken and abs(p[-1][1] - value) <= tolerance]
            if near:
                i = min(near)[1]
                taken.add(i)
                next_open.append(open_pieces[i] + [(fixed, value)])
            else:
                next_open.append([(fixed, value)])
        done.extend(p for i, p in enumerate(open_pieces) if i not in taken)
        open_pieces = next_open
    return done + open_pieces


def main():
    if len(sys.argv) != 8:
        sys.exit(__doc__)
    binary, config, rpm_spec, wobs, wob_spec, rpms, output = sys.argv[1:]
    along_rpm = [(float(w) * 1e3, critical(binary, config, f"bit.wob={w} kN", f"bit.rpm={rpm_spec}"))
                 for w in wobs.split(",")]
    along_wob = [(float(r), critical(binary, config, f"bit.rpm={r}", f"bit.wob={wob_spec} kN"))
                 for r in rpms.split(",")]
    lines = [f"# linear stability boundary of {config} (bitbounce stability; RPM {rpm_spec} at each WOB,"
             f" WOB {wob_spec} kN at each RPM)", "bit.rpm,bit.wob"]
    for piece in pieces(along_rpm, 12.0):
        lines.extend(f"{rpm!r},{wob!r}" for wob, rpm in piece)
        lines.append("")
    for piece in pieces(along_wob, 25e3):
        lines.extend(f"{rpm!r},{wob!r}" for rpm, wob in piece)
        lines.append("")
    with open(output, "w") as f:
        f.write("\n".join(lines) + "\n")
    for wob, values in along_rpm:
        print(f"WOB {wob / 1e3:g} kN: critical RPM {', '.join(f'{r:.2f}' for r in values) or 'none'}")
    for rpm, values in along_wob:
        print(f"{rpm:g} rpm: critical WOB {', '.join(f'{w / 1e3:.2f} kN' for w in values) or 'none'}")


if __name__ == "__main__":
    main()
