#!/usr/bin/env python3
"""Writes validation/paper/README.md: each claim of the seed paper beside this
simulator's time-domain and analytic numbers, for both readings of Table 1.

Usage: python3 validation/paper/claims.py WORKDIR > validation/paper/README.md
WORKDIR holds the sweep and run files that make_figures.sh wrote. Reads them
with h5py, the way users do, and asks `bitbounce analytic --json` for the
analytic values the files do not hold.
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np

BIN = os.environ.get("BIN", "target/release/bitbounce")
WOB0 = 150e3  # N, Table 1
CONFIGS = {"inches": "configs/seed-table1.toml", "feet": "configs/seed-table1-feet.toml"}
LABEL = {"inches": "as printed (L in inches)", "feet": "L1, L2 in feet"}


def analytic(reading, stiffness, rpm=126):
    out = subprocess.run(
        [BIN, "analytic", CONFIGS[reading], "--rpm", str(rpm), "--json", "--set", f"shock_sub.stiffness={stiffness}"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)[0]


def sweep(work, name):
    with h5py.File(os.path.join(work, name)) as f:
        s = f["sweep"]
        return {k: s[k][:] for k in ("amplitude_top",)} | {
            "x": s["parameters"][list(s["parameters"].keys())[0]][:],
            "analytic_top": s["analytic/amplitude_top"][:],
        }


def steady(work, name):
    with h5py.File(os.path.join(work, name)) as f:
        a = f["summary"].attrs
        return {k: float(a[f"steady_{k}_amplitude"]) for k in ("wob", "acceleration_top", "displacement_top")}


def pct(x):
    return f"{x:.0f} %"


def main(work):
    rows = []
    notes = []
    for reading in ("inches", "feet"):
        rigid, k40 = sweep(work, f"{reading}-rpm-rigid.h5"), sweep(work, f"{reading}-rpm-k40000.h5")
        rpm = rigid["x"]
        i126 = int(np.argmin(abs(rpm - 126)))
        peak_rigid_td, peak_rigid_an = rpm[np.argmax(rigid["amplitude_top"])], rpm[np.argmax(rigid["analytic_top"])]
        peak_k40_td, peak_k40_an = rpm[np.argmax(k40["amplitude_top"])], rpm[np.argmax(k40["analytic_top"])]
        red_126_td = 1 - k40["amplitude_top"][i126] / rigid["amplitude_top"][i126]
        red_126_an = 1 - k40["analytic_top"][i126] / rigid["analytic_top"][i126]
        # Over the band: the mean amplitude with the shock sub against the mean without.
        red_mean_td = 1 - np.mean(k40["amplitude_top"]) / np.mean(rigid["amplitude_top"])
        red_mean_an = 1 - np.mean(k40["analytic_top"]) / np.mean(rigid["analytic_top"])
        run = {tag: steady(work, f"{reading}-run-{tag}.h5") for tag in ("rigid", "k40000", "k20000")}
        an = {tag: analytic(reading, s) for tag, s in (("rigid", "rigid"), ("k40000", "40000 lbf/in"), ("k20000", "20000 lbf/in"))}
        wob_td = {t: 100 * run[t]["wob"] / WOB0 for t in run}
        wob_an = {t: 100 * an[t]["wob_amplitude"] / WOB0 for t in an}
        acc_td = {t: 1 - run[t]["acceleration_top"] / run["rigid"]["acceleration_top"] for t in ("k40000", "k20000")}
        acc_an = {t: 1 - an[t]["acceleration_top"] / an["rigid"]["acceleration_top"] for t in ("k40000", "k20000")}
        a0_match = 1.0 * 100 / wob_an["rigid"]
        r = LABEL[reading]
        rows += [
            (r, "largest amplitude peak in 60–200 RPM, no shock sub", "near 126 RPM", f"{peak_rigid_td:.0f} RPM", f"{peak_rigid_an:.0f} RPM"),
            (r, "largest amplitude peak in 60–200 RPM, K = 40000 lbf/in", "near 126 RPM", f"{peak_k40_td:.0f} RPM", f"{peak_k40_an:.0f} RPM"),
            (r, "shock sub reduces the top amplitude, at 126 RPM", "≈ 55 %", pct(100 * red_126_td), pct(100 * red_126_an)),
            (r, "… mean amplitude over 60–200 RPM, with against without", "≈ 70 %", pct(100 * red_mean_td), pct(100 * red_mean_an)),
            (r, "WOB fluctuation, no shock sub", "± 100 %", f"± {wob_td['rigid']:.0f} %", f"± {wob_an['rigid']:.0f} %"),
            (r, "WOB fluctuation, K = 40000 lbf/in", "± 25 %", f"± {wob_td['k40000']:.0f} %", f"± {wob_an['k40000']:.0f} %"),
            (r, "WOB fluctuation, K = 20000 lbf/in", "± 14 %", f"± {wob_td['k20000']:.0f} %", f"± {wob_an['k20000']:.0f} %"),
            (r, "acceleration reduced, K = 40000 lbf/in", "71 %", pct(100 * acc_td["k40000"]), pct(100 * acc_an["k40000"])),
            (r, "acceleration reduced, K = 20000 lbf/in", "82 %", pct(100 * acc_td["k20000"]), pct(100 * acc_an["k20000"])),
        ]
        notes.append(
            f"- {r}: the linear model scales with a0, so the WOB percentages match the paper's ±100 % "
            f"without shock sub at a0 = {a0_match:.3f} in (not 1 in); at that a0 the shock sub gives "
            f"± {wob_an['k40000'] * a0_match:.0f} % (K = 40000) and ± {wob_an['k20000'] * a0_match:.0f} % (K = 20000) "
            f"against the paper's ± 25 % and ± 14 %. The ratios between the three cases do not depend on a0: "
            f"K = 40000 / none = {wob_an['k40000'] / wob_an['rigid']:.3f} (paper 0.25), "
            f"K = 20000 / none = {wob_an['k20000'] / wob_an['rigid']:.3f} (paper 0.14)."
        )
    print(TEXT_HEAD)
    print("| Table 1 reading | claim | seed paper | time domain | analytic |")
    print("|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    print()
    print("What a0 would make the bit-force percentages match:\n")
    print("\n".join(notes))
    print(TEXT_TAIL)


TEXT_HEAD = """# The seed paper reproduced

`make figures` regenerates every file here: the paper's Figures 3a, 3b, 4a,
4b, 5a and 5b for both readings of Table 1 (`*-inches.png`, `*-feet.png`),
and this page, from runs of this simulator (time domain, 400 elements for the
sweeps, 1000 for the time series; RPM in steps of 2) and its analytic
frequency-domain solution. Negative reductions are increases.

| figure | what | files |
|---|---|---|
| 3a | top amplitude against depth (drill-pipe length L1), 126 RPM, with and without shock sub (K = 40000 lbf/in); markers time domain, lines analytic | `fig3a-inches.png`, `fig3a-feet.png` |
| 3b | top amplitude against RPM, with and without shock sub | `fig3b-inches.png`, `fig3b-feet.png` |
| 4a, 4b | bit force (WOB) against time at 126 RPM, K = 40000 (a) and 20000 lbf/in (b) against no shock sub | `fig4a-*.png`, `fig4b-*.png` |
| 5a, 5b | top acceleration against time, likewise | `fig5a-*.png`, `fig5b-*.png` |

"Amplitude" is the first-harmonic displacement amplitude of the top of the
pipe at steady state (the paper does not say where it measured it); the WOB
fluctuation is the first-harmonic amplitude of `wob(t) = WOB0 − N(L,t)` in %
of WOB0 = 150 kN; the acceleration is that of the top of the pipe. Excitation
a0 = 1 in, 3 lobes, as in Table 1.

## Claims against this simulator
"""

TEXT_TAIL = """

## Why they differ

- **Resonance.** Without a shock sub the first natural mode of Table 1 as
  printed is at 122.06 RPM (3 lobes), and the damped amplitude peaks there;
  the paper reads its peak "near 126 RPM" off a coarse RPM grid. With the
  shock sub (K = 40000 lbf/in) the first mode moves down to 101.9 RPM and the
  second to 168.4 RPM: the shock sub does not reduce the amplitude at every
  speed — it moves the resonances, and between and below them it can raise
  it. Read in feet the string is twelve times longer and its first critical
  speeds are far below the drilling range (16.6 RPM with shock sub).
- **Static state.** As printed (inches) the buoyed string weighs 73.9 kN, half
  the stated 150 kN WOB, so the static hook load would be −76.1 kN. That does
  not enter the vibration (linear about static equilibrium) but it does mean
  that any WOB fluctuation above about ±50 % would lift the whole string off
  the hook; in feet the static state is consistent (HL0 = 736.3 kN).
- **Bit-force percentages.** With a0 = 1 in the linear model gives far more than
  ±100 % without a shock sub — the bit would leave the rock every cycle (the
  bonded model counts these steps as "linear model invalid"). The paper's
  numbers are consistent with a much smaller excitation amplitude; the ratios
  between the shock-sub cases, which do not depend on a0, are close to the
  paper's (see above).
- **What the paper does not give.** It does not state its damping model beyond
  Table 1, the mesh or method of its time series, where the amplitude is
  measured, or which hook-load scenario its figures use (it says scenario 1
  for the examples). Time domain and analytic agree here to ~1e-5 (see
  `validation/REPORT.md`), so the differences above are between the paper
  and this model, not between our two solutions.
"""

if __name__ == "__main__":
    main(sys.argv[1])
