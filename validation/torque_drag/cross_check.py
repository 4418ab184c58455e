#!/usr/bin/env python3
"""Cross-check of `bitbounce torque-drag` against an independent published
implementation of Johancsik's soft-string model: the `torque_drag` package
on PyPI (Pro Well Plan AS, version 0.1.1, "Model Source: SPE-11380-PA").

    python3 -m pip install --no-deps torque_drag==0.1.1   # pure Python; plotly only for its plots
    cargo build --release -p bitbounce
    python3 validation/torque_drag/cross_check.py          # exit 1 if any figure differs by more than 1 %

Both codes are run on the J-well (configs/j-well.toml) at bitbounce's own
calculation nodes (read from its HDF5 output), so the trajectory is the same
and only the torque & drag arithmetic is compared. Two cases:

A. uniform string: every section given the drill pipe's area, a 5.5 in body
   and 7 in tool joints (`--set`), which the package models directly as one
   pipe (od = 7 in for the torque radius, id chosen so that its steel area
   is the pipe's 5.87 in^2);
B. the shipped two-section J-well (pipe and collars). The package has one
   pipe size, so its pipe is given the collars' area and each node its own
   "fluid density" such that the package's per-node buoyed weight,
   rhod·g·A_pkg·(1 − rhof_i/rhod), equals bitbounce's β ρ g A of the section
   there. (The collars' tool_joint_od is set to 7 in so that both codes use
   one torque radius.)

How the two conventions map (both tension positive):
- modes: package "hoisting" = trip_out, "lowering" = trip_in, "static"
  (no axial friction, torque from the normal force) = rotating;
- bit force: the package starts its force at the bit at `+wob` kN, i.e. its
  `wob` is a force in the tension-positive convention. bitbounce's WOB0 is a
  compression, positive, so rotating on bottom is the package's static case
  with wob = −WOB0 (−150 kN) and tbit = the torque on bit;
- the package ignores a scalar `fric` (it always uses 0.24); a list of one
  coefficient per node is passed;
- expected small differences: the package uses g = 9.81 m/s² (bitbounce
  9.80665: +0.035 %), inches as 1/39.37 m, and steps each node with the
  weight and mean inclination of the interval above it while using the dθ
  of the interval below, which drops the bottom interval's weight (one
  ≤ 1 m element, ~0.2 % of a hook load) — all well inside 1 %.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py

try:
    import torque_drag
except ImportError:
    sys.exit("the torque_drag package is missing: python3 -m pip install --no-deps torque_drag==0.1.1")

ROOT = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("BITBOUNCE", ROOT / "target" / "release" / "bitbounce"))
CONFIG = ROOT / "configs" / "j-well.toml"
TOLERANCE = 0.01
G_PACKAGE = 9.81
INCH = 0.0254

CASES = {
    "A uniform string": [
        "string.sections.1.area=5.87 in^2",
        "string.sections.1.outer_diameter=5.5 in",
        "string.sections.1.tool_joint_od=7 in",
    ],
    "B J-well as shipped (collars' tool_joint_od = 7 in)": ["string.sections.1.tool_joint_od=7 in"],
}


def run_bitbounce(overrides, out):
    args = [str(BINARY), "torque-drag", str(CONFIG), "--json", "-o", str(out)]
    for o in overrides:
        args += ["--set", o]
    result = subprocess.run(args, check=True, capture_output=True, text=True)
    return json.loads(result.stdout)


def model_facts(overrides):
    """Section lengths, areas, densities and fluid density from `check --json`."""
    args = [str(BINARY), "check", str(CONFIG), "--json"]
    for o in overrides:
        args += ["--set", o]
    check = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    return check["sections"]


def package_trajectory(md, inc, azi):
    """Points in the form the package takes from well_profile (degrees, deltas from the point above)."""
    points = []
    for k in range(len(md)):
        previous = k - 1 if k else 0
        points.append({
            "md": float(md[k]),
            "inc": math.degrees(inc[k]),
            "azi": math.degrees(azi[k]),
            "delta": {
                "md": float(md[k] - md[previous]),
                "inc": math.degrees(inc[k] - inc[previous]),
                "azi": math.degrees(azi[k] - azi[previous]),
            },
        })
    return points


def compare(name, overrides, workdir):
    out = Path(workdir) / "td.h5"
    ours = run_bitbounce(overrides, out)
    sections = model_facts(overrides)
    with h5py.File(out) as f:
        md = f["torque_drag/md"][:]
        inc = f["torque_drag/inclination"][:]
        azi = f["torque_drag/azimuth"][:]
        profiles = {m: f[f"torque_drag/{m}/axial_force"][:] for m in ours["hook_load"]}
    mu = ours["friction"][0]["coefficient"]
    fluid = float(sections[0]["density_kg_m3"]) * (1 - sections[0]["buoyancy_factor"])
    rho_steel = sections[0]["density_kg_m3"]
    area_max = max(s["area_m2"] for s in sections)
    radius = 3.5 * INCH  # 7 in tool joints everywhere
    # Package pipe: od = 7 in (torque radius), id so that its steel area is area_max.
    od_in = 2 * radius / INCH
    id_in = math.sqrt(od_in**2 - 4 * area_max / math.pi / INCH**2)
    # Per-node "fluid density" making rhod·A_max·(1 − rhof/rhod) = (ρ − ρ_f)·A of the section
    # holding the interval above the node (the interval the package weighs there).
    bottoms = []
    depth = 0.0
    for s in sections:
        depth += s["length_m"]
        bottoms.append((depth, s["area_m2"]))
    rhof = []
    for k in range(len(md)):
        mid = 0.5 * (md[k] + md[max(k - 1, 0)])
        area = next((a for b, a in bottoms if mid <= b + 1e-9), bottoms[-1][1])
        rhof.append((rho_steel - (rho_steel - fluid) * area / area_max) / 1000.0)
    dims = {"pipe": {"od": od_in, "id": id_in, "length": float(md[-1]), "shoe": float(md[-1])}, "odAnn": 8.5}
    common = dict(densities={"rhof": rhof, "rhod": rho_steel / 1000.0}, fric=[mu] * len(md), torque_calc=True)
    wob_kn = ours["wob_n"] / 1e3
    tbit_knm = ours["bit_torque_n_m"] / 1e3
    off = torque_drag.calc(package_trajectory(md, inc, azi), dims, case="all", wob=0, tbit=0, **common)
    on = torque_drag.calc(package_trajectory(md, inc, azi), dims, case="static", wob=-wob_kn, tbit=tbit_knm, **common)
    theirs = {
        "trip_out": (off.force["hoisting"], None),
        "trip_in": (off.force["lowering"], None),
        "rotating_off_bottom": (off.force["static"], off.torque["static"]),
        "rotating_on_bottom": (on.force["static"], on.torque["static"]),
    }
    print(f"\n{name}: {len(md)} nodes, μ = {mu}, WOB0 = {wob_kn:.1f} kN, torque on bit {tbit_knm:.1f} kN·m")
    print(f"  {'mode':<22} {'bitbounce kN':>13} {'torque_drag kN':>15} {'diff %':>8} {'profile %':>10}"
          f" {'bitbounce kN·m':>15} {'torque_drag kN·m':>17} {'diff %':>8}")
    worst = 0.0
    for mode, (force, torque) in theirs.items():
        hook = ours["hook_load"][mode] / 1e3
        d_hook = 100 * (force[0] - hook) / hook
        # Largest difference along the string, relative to the hook load.
        profile = 100 * max(abs(a / 1e3 - b) for a, b in zip(profiles[mode], force)) / abs(hook)
        row = f"  {mode:<22} {hook:>13.3f} {force[0]:>15.3f} {d_hook:>8.3f} {profile:>10.3f}"
        worst = max(worst, abs(d_hook), profile)
        if torque is not None:
            t_ours = ours["surface_torque"][mode] / 1e3
            d_t = 100 * (torque[0] - t_ours) / t_ours
            worst = max(worst, abs(d_t))
            row += f" {t_ours:>15.4f} {torque[0]:>17.4f} {d_t:>8.3f}"
        print(row)
    return worst


def main():
    if not BINARY.exists():
        sys.exit(f"{BINARY} not found: cargo build --release -p bitbounce (or set BITBOUNCE)")
    print(f"torque_drag {getattr(torque_drag, '__version__', '0.1.1')} from {Path(torque_drag.__file__).parent}")
    with tempfile.TemporaryDirectory() as workdir:
        worst = max(compare(name, overrides, workdir) for name, overrides in CASES.items())
    verdict = "PASS" if worst <= 100 * TOLERANCE else "FAIL"
    print(f"\nlargest difference {worst:.3f} % (tolerance {100 * TOLERANCE:.0f} %): {verdict}")
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
