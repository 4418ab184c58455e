# %% [markdown]
# # Seed Figure 3b from Python: top amplitude against RPM, with and without shock sub
#
# Liland & Belayneh's Figure 3b: the first-harmonic displacement amplitude of
# the top of the pipe at steady state against the rotary speed, Table 1 as
# printed (lengths in inches), with the shock sub (K = 40000 lbf/in) and
# without it (rigid). Lines: the analytic frequency-domain solution; markers:
# time-domain runs to steady state (a sweep), on the resonance peaks and at
# the seed's 126 RPM. The claims checked are those of validation/paper/README.md.
#
# A plain Python file with `# %%` cells: open it in Jupyter (jupytext) or VS
# Code, or run it as a script; python/tests runs it (`make test`). Figures go
# to `$BITBOUNCE_FIGURES` (default out/notebooks/) when matplotlib is there.

# %%
import os
import warnings
from pathlib import Path

import numpy as np

import bitbounce

REPO = Path(__file__).resolve().parents[2] if "__file__" in globals() else Path.cwd()
CONFIG = REPO / "configs" / "seed-table1.toml"
SUBS = {"K = 40000 lbf/in": "40000 lbf/in", "no shock sub": "rigid"}
configs = {label: bitbounce.load(CONFIG, set={"shock_sub.stiffness": sub}) for label, sub in SUBS.items()}

# %% [markdown]
# ## Critical speeds and the analytic curves

# %%
critical = {label: bitbounce.modes(config, n=2)["critical_rpm"].to_numpy() for label, config in configs.items()}
rpm = np.linspace(60, 200, 2801)  # 0.05 RPM
curves = {label: bitbounce.analytic(config, rpm=rpm) for label, config in configs.items()}
for label, c in critical.items():
    print(f"{label}: critical speeds {c.round(2)} RPM")

# %% [markdown]
# ## Time domain on the peaks and at 126 RPM (400 elements, as validation/paper)

# %%
markers = sorted({round(float(critical["K = 40000 lbf/in"][0]), 2), round(float(critical["no shock sub"][0]), 2), 126.0})
sweeps = {}
with warnings.catch_warnings():
    warnings.simplefilter("ignore", bitbounce.ConfigWarning)
    for label, sub in SUBS.items():
        small = bitbounce.load(CONFIG, set={"shock_sub.stiffness": sub, "simulation.elements": 400,
                                            "simulation.output_interval": "5 ms"})
        sweeps[label] = bitbounce.sweep(small, vary={"bit.rpm": markers}, analytic=True,
                                        max_duration="120 s", tolerance=1e-5)
for label, frame in sweeps.items():
    print(label)
    print(frame[["bit.rpm", "amplitude_top", "analytic/amplitude_top", "settled"]].to_string(index=False))

# %% [markdown]
# ## Checks: the time domain on the analytic curve, and the seed's claims as this model gives them

# %%
for label, frame in sweeps.items():
    assert frame["settled"].all(), frame
    # Every marker on the analytic line within 1e-3 relative, the bound
    # validation/REPORT.md's resonance sweeps hold on this mesh: the
    # 400-element string's modes are ~1e-5 off the continuum's, which a
    # lightly damped peak amplifies by its quality factor (tens).
    error = np.abs(frame["amplitude_top"] / frame["analytic/amplitude_top"] - 1)
    assert (error < 1e-3).all(), (label, error.max())
    print(f"{label}: largest time-domain vs analytic difference {error.max():.2e}")

peak = {label: float(rpm[np.argmax(curves[label]["amplitude_top"].to_numpy())]) for label in configs}
# validation/paper/README.md: the largest peak in 60-200 RPM is at 122 RPM without the
# shock sub and at 168 RPM with it (the paper reads "near 126 RPM" off a coarse grid).
assert abs(peak["no shock sub"] - 122) < 0.5 and abs(peak["K = 40000 lbf/in"] - 168) < 0.5, peak
# Each peak is its string's critical speed (light damping).
assert abs(peak["no shock sub"] - critical["no shock sub"][0]) < 0.5
assert abs(peak["K = 40000 lbf/in"] - critical["K = 40000 lbf/in"][1]) < 0.5
at_126 = {label: float(np.interp(126.0, rpm, curves[label]["amplitude_top"])) for label in configs}
reduction = 1 - at_126["K = 40000 lbf/in"] / at_126["no shock sub"]
# The README's "shock sub reduces the top amplitude at 126 RPM": 81 % here (the paper: about 55 %).
assert abs(reduction - 0.81) < 0.01, reduction
print(f"peaks {peak}; the shock sub reduces the top amplitude at 126 RPM by {reduction:.0%}")

# %% [markdown]
# ## The figure

# %%
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
if plt is not None:
    figures = Path(os.environ.get("BITBOUNCE_FIGURES", REPO / "out" / "notebooks"))
    figures.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (label, curve), colour in zip(curves.items(), ["tab:blue", "tab:red"]):
        ax.plot(rpm, curve["amplitude_top"] / 0.0254, color=colour, label=f"{label} (analytic)")
        frame = sweeps[label]
        ax.plot(frame["bit.rpm"], frame["amplitude_top"] / 0.0254, "o", color=colour, label=f"{label} (time domain)")
    ax.set_xlabel("rotary speed, RPM")
    ax.set_ylabel("top amplitude, in")
    ax.set_title("Seed Figure 3b: Table 1 as printed, a0 = 1 in, 3 lobes")
    ax.legend()
    fig.tight_layout()
    fig.savefig(figures / "fig3b-python.png", dpi=100)
    print("wrote", figures / "fig3b-python.png")
