"""The lumped bit without a shock sub (issue 11): is its bouncing chaotic,
and which statistics converge at the default step?

The case: configs/seed-table1-feet.toml with `bit.contact = "unilateral"`,
`shock_sub.stiffness = "rigid"`, `bit.amplitude = "0.3 in"` (126 RPM).

    python3 validation/lumped/convergence.py table [DURATION_S]   # step -> statistics (default 300 s)
    python3 validation/lumped/convergence.py divergence [DURATION_S]  # nearby starts (default 120 s)

`table` runs the explicit scheme at Courant 1, 0.97, 0.94, 0.5, 0.25,
0.125 and the implicit one at 1, 0.97, 1.03, 0.94, 1.06, 0.5, 0.25, 0.125
x the wave limit (0.59195 ms) with rho_infinity 0.9 and 0, and prints the
steady part's (second half's) statistics. `divergence` runs each scheme at
its default step with WOB0 and WOB0 (1 + 1e-9), (1 + 1e-7) and prints the
largest bit-displacement difference in 5 s windows, relative to the
displacement's standard deviation: growing then decaying is a stable
orbit; growing to O(1) would be chaos.

Needs the release binary (cargo build --release), h5py and numpy.
"""
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "target", "release", "bitbounce")
CONFIG = os.path.join(ROOT, "configs", "seed-table1-feet.toml")
CASE = ["bit.contact=unilateral", "shock_sub.stiffness=rigid", "bit.amplitude=0.3 in"]
WAVE_LIMIT = 5.9195e-4  # s: the feet mesh's min dx/a
WOB0 = 150.0  # kN


def run(out, scheme, factor, duration, rho=0.9, eps=0.0):
    sets = CASE + [f"simulation.duration={duration} s", "simulation.output_interval=1 ms",
                   f"bit.wob={WOB0 * (1 + eps)!r} kN"]
    if scheme == "implicit":
        sets += ["simulation.scheme=implicit", f"simulation.time_step={WAVE_LIMIT * factor!r} s",
                 f"simulation.rho_infinity={rho}"]
    else:
        sets += [f"simulation.courant={factor}"]
    args = [BIN, "run", CONFIG, "-o", out, "--overwrite", "--quiet", "--force"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)


def statistics(path, duration):
    with h5py.File(path, "r") as f:
        a = f["summary"].attrs
        lift_off = f["events/lift_off_time"][:]
        flight = f["events/flight_duration"][:]
        steady = (lift_off >= duration / 2) & np.isfinite(flight)
        return [float(a["bounces_per_second"]), float(a["lift_off_fraction"]), 1e3 * float(flight[steady].mean()),
                float(a["steady_contact_wob_mean"]) / 1e3, float(a["steady_contact_wob_rms"]) / 1e3,
                float(a["steady_contact_wob_max"]) / 1e3]


def table(duration):
    jobs = [("explicit", c, None) for c in (1.0, 0.97, 0.94, 0.5, 0.25, 0.125)]
    jobs += [("implicit", f, rho) for rho in (0.9, 0.0) for f in (1.0, 0.97, 1.03, 0.94, 1.06, 0.5, 0.25, 0.125)]
    with tempfile.TemporaryDirectory() as tmp:
        def one(job):
            scheme, factor, rho = job
            out = os.path.join(tmp, f"{scheme}-{factor}-{rho}.h5")
            run(out, scheme, factor, duration, rho if rho is not None else 0.9)
            return statistics(out, duration)
        rows = list(ThreadPoolExecutor(2).map(one, jobs))
    print(f"{duration} s, steady part {duration / 2} s")
    print("| scheme, step | bounces/s | lift-off fraction | mean flight ms | mean contact WOB kN "
          "| RMS contact WOB kN | peak contact force kN |")
    print("|---|---|---|---|---|---|---|")
    for (scheme, factor, rho), s in zip(jobs, rows):
        label = f"explicit, Courant {factor}" if rho is None else f"implicit ρ∞ = {rho}, {factor} × wave limit"
        print(f"| {label} | {s[0]:.3f} | {s[1]:.4f} | {s[2]:.2f} | {s[3]:.2f} | {s[4]:.2f} | {s[5]:.1f} |")


def divergence(duration):
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in ("explicit", "implicit"):
            paths = {}
            for eps in (0.0, 1e-9, 1e-7):
                paths[eps] = os.path.join(tmp, f"{scheme}-{eps}.h5")
                run(paths[eps], scheme, 1.0, duration, eps=eps)
            with h5py.File(paths[0.0], "r") as f:
                u0 = f["probes/bit/displacement"][:]
            scale = np.std(u0[len(u0) // 2:])
            window = len(u0) * 5 // duration
            for eps in (1e-9, 1e-7):
                with h5py.File(paths[eps], "r") as f:
                    d = np.abs(f["probes/bit/displacement"][:] - u0) / scale
                worst = [d[i:i + window].max() for i in range(0, len(d) - window + 1, window)]
                print(f"{scheme} {eps:.0e}: " + " ".join(f"{w:.1e}" for w in worst))


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "table"
    if what == "table":
        table(int(sys.argv[2]) if len(sys.argv) > 2 else 300)
    else:
        divergence(int(sys.argv[2]) if len(sys.argv) > 2 else 120)
