#!/usr/bin/env python3
"""The linear stability boundary of an RGD config in the WOB x RPM plane, as
a CSV file for `bitbounce plot --boundary`.

For each WOB of a list, `bitbounce stability CONFIG --set bit.wob=W --vary
bit.rpm=SPEC --json` finds every critical RPM along the RPM range (the sign
changes of the rightmost root's growth rate, bisected to 2^-40 of a step).
The k-th critical RPM of consecutive WOBs with the same number of critical
RPMs forms the k-th branch of the curve; where that number changes the
branches are cut (a blank line), so no two unrelated points are joined.

usage: boundary.py BIN CONFIG RPM_SPEC WOB_LIST_KN OUT.csv
  e.g. boundary.py target/release/bitbounce configs/rgd-vertical.toml \
       100:260:10 60,80,100,120 out/boundary.csv
"""
import json
import subprocess
import sys


def critical_rpms(binary, config, rpm_spec, wob_kn):
    out = subprocess.run(
        [binary, "stability", config, "--set", f"bit.wob={wob_kn} kN", "--vary", f"bit.rpm={rpm_spec}", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return sorted(c["value"] for c in json.loads(out)["critical"])


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    binary, config, rpm_spec, wobs, output = sys.argv[1:]
    rows = [(float(w) * 1e3, critical_rpms(binary, config, rpm_spec, w)) for w in wobs.split(",")]
    lines = ["# linear stability boundary of " + config + " (bitbounce stability, rpm spec " + rpm_spec + ")",
             "bit.rpm,bit.wob"]
    # Runs of consecutive WOBs with the same count of critical RPMs.
    runs, start = [], 0
    for i in range(1, len(rows) + 1):
        if i == len(rows) or len(rows[i][1]) != len(rows[start][1]):
            runs.append(rows[start:i])
            start = i
    for run in runs:
        for k in range(len(run[0][1])):
            lines.extend(f"{rpms[k]!r},{wob!r}" for wob, rpms in run)
            lines.append("")
    with open(output, "w") as f:
        f.write("\n".join(lines) + "\n")
    for wob, rpms in rows:
        print(f"WOB {wob / 1e3:g} kN: critical RPM {', '.join(f'{r:.2f}' for r in rpms) or 'none'}")


if __name__ == "__main__":
    main()
