"""analytic, modes, torque_drag, check and sweep from Python against the CLI:
its --json output (parsed: serde's shortest round-trip text, so equal floats
are equal bits) and its sweep file read with h5py."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import bitbounce
from compare import same_value, walk
from conftest import CONFIGS, REPO, cli, set_args

SEED = CONFIGS / "seed-table1.toml"


def equal_json(ours, theirs, where="") -> list[str]:
    """Differences between two JSON-like documents; a JSON null stands for NaN."""
    if isinstance(theirs, dict):
        if sorted(ours) != sorted(theirs):
            return [f"{where}: keys {sorted(theirs)} vs {sorted(ours)}"]
        return [d for k in theirs for d in equal_json(ours[k], theirs[k], f"{where}.{k}")]
    if isinstance(theirs, list):
        if len(ours) != len(theirs):
            return [f"{where}: {len(theirs)} items vs {len(ours)}"]
        return [d for i, (a, b) in enumerate(zip(ours, theirs)) for d in equal_json(a, b, f"{where}[{i}]")]
    if theirs is None and isinstance(ours, float) and math.isnan(ours):
        return []
    if isinstance(theirs, (int, float)) and not isinstance(theirs, bool):
        return [] if same_value(ours, theirs) else [f"{where}: {theirs!r} vs {ours!r}"]
    return [] if ours == theirs else [f"{where}: {theirs!r} vs {ours!r}"]


@pytest.mark.parametrize("config", ["seed-table1.toml", "seed-table1-no-shock-sub.toml"])
def test_analytic_equals_the_cli_json(config):
    # 0.5 RPM steps over 60-200 pass within 0.05 RPM of Table 1's peaks (101.94, 122.06, 168.36 RPM).
    reference = json.loads(cli("analytic", CONFIGS / config, "--rpm", "60:200:0.5", "--json").stdout)
    rpm = 60 + np.arange(281) * 0.5  # the CLI's A + i·STEP
    frame = bitbounce.analytic(bitbounce.load(CONFIGS / config), rpm=rpm)
    assert len(frame) == len(reference) == 281
    ours = [{name: float(frame[name][i]) for name in frame.columns} for i in range(len(frame))]
    assert equal_json(ours, reference) == []
    # The same from the CLI's range text.
    again = bitbounce.analytic(CONFIGS / config, rpm="60:200:0.5")
    assert np.array_equal(again["wob_amplitude"].to_numpy(), frame["wob_amplitude"].to_numpy())
    assert frame.attrs["units"]["wob_amplitude"] == "N"


def test_analytic_peak_is_at_the_first_critical_speed():
    # Independent of the CLI: the damped response of the bit-held string peaks
    # near its first undamped critical speed (light damping: within 1 RPM).
    config = bitbounce.load(CONFIGS / "seed-table1-no-shock-sub.toml")
    critical = bitbounce.modes(config, n=1)["critical_rpm"][0]
    rpm = np.linspace(critical - 10, critical + 10, 2001)
    response = bitbounce.analytic(config, rpm=rpm)
    peak = rpm[int(np.argmax(response["amplitude_top"].to_numpy()))]
    assert abs(peak - critical) < 1.0, (peak, critical)


def test_modes_equal_the_cli_json():
    reference = json.loads(cli("modes", SEED, "-n", "6", "--json").stdout)
    frame = bitbounce.modes(bitbounce.load(SEED), n=6)
    assert frame.attrs["lobes"] == reference["lobes"] and frame.attrs["elements"] == reference["elements"]
    plain = lambda v: v.item() if hasattr(v, "item") else v  # numpy scalars; "kind" is text
    ours = [{name: plain(frame[name][i]) for name in frame.columns} for i in range(len(frame))]
    assert equal_json(ours, reference["modes"]) == []


def test_torque_drag_equals_the_cli_json(monkeypatch):
    monkeypatch.chdir(REPO)
    reference = json.loads(cli("torque-drag", "configs/j-well.toml", "--json", cwd=REPO).stdout)
    assert equal_json(bitbounce.torque_drag(bitbounce.load("configs/j-well.toml")), reference) == []


def test_check_equals_the_cli_json():
    overrides = {"simulation.elements": 400}
    reference = json.loads(cli("check", SEED, "--json", *set_args(overrides)).stdout)
    assert equal_json(bitbounce.load(SEED, set=overrides).check(), reference) == []


def test_sweep_frame_equals_the_cli_sweep_file(tmp_path):
    overrides = {"simulation.elements": 200}
    # Off resonance, on the shock sub's first peak, and the seed's 126 RPM; two shock subs.
    rpms = [100.0, 101.938598, 126.0]
    subs = ["40000 lbf/in", "rigid"]
    target = tmp_path / "cli-sweep.h5"
    cli(
        "sweep", SEED, "--quiet", "--analytic", "--max-duration", "20 s", *set_args(overrides),
        "--vary", "shock_sub.stiffness=" + ",".join(subs), "--vary", "bit.rpm=" + ",".join(map(repr, rpms)),
        "-o", target,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frame = bitbounce.sweep(
            bitbounce.load(SEED, set=overrides),
            vary={"shock_sub.stiffness": subs, "bit.rpm": np.array(rpms)},
            threads=1,
            analytic=True,
            max_duration="20 s",
        )
    datasets, attributes = walk(target)
    assert len(frame) == 6
    checked = 0
    for key, values in datasets.items():
        relative = key[len("/sweep/"):]
        name = relative.removeprefix("parameters/")
        # Whole-sweep data of other lengths (the onset grid, a dense analytic curve) beside the table.
        ours = frame[name].to_numpy() if name in frame else frame.attrs["extra"][relative]
        assert np.array_equal(ours.view(np.uint64), values.view(np.uint64)), key
        checked += 1
    assert checked == len(datasets) and "amplitude_top" in frame and "analytic/amplitude_top" in frame
    # First key slowest, as the CLI.
    assert list(frame["bit.rpm"]) == rpms * 2
    for name, value in attributes["/"].items():
        assert same_value(value, frame.attrs["file"][name]), name
    # open() reads the CLI's file into the same frame.
    opened = bitbounce.open(target)
    assert opened.columns.tolist() == frame.columns.tolist()
    for column in frame.columns:
        assert np.array_equal(opened[column].to_numpy().view(np.uint64), frame[column].to_numpy().view(np.uint64))


def test_sweep_bad_vary_is_config_error():
    with pytest.raises(bitbounce.ConfigError, match="bit.colour|colour"):
        bitbounce.sweep(SEED, vary={"bit.colour": [1, 2]}, max_duration="1 s")
