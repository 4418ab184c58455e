"""Units of the run summary's attributes (``/summary`` in the run file).

The file stores the values in SI without a units attribute each; the names
follow a few patterns (README, *Output (HDF5)*), which this reads. A name no
pattern covers gets ``""`` rather than a guess.
"""

from __future__ import annotations

#: Series of the steady-state fit (``steady_<series>_{amplitude,mean,peak,phase}``) and their units.
_SERIES = {
    "wob": "N",
    "hook_load": "N",
    "hook_load_scenario1": "N",
    "hook_load_scenario2": "N",
    "displacement_top": "m",
    "displacement_collar_bottom": "m",
    "acceleration_top": "m/s^2",
    "acceleration_collar_bottom": "m/s^2",
}

_EXACT = {
    "static_wob": "N",
    "static_hook_load": "N",
    "buoyed_weight": "N",
    "dt": "s",
    "courant": "1",
    "steps": "1",
    "simulated_time": "s",
    "first_tensile_wob_time": "s",
    "tensile_wob_steps": "1",
    "tensile_wob_fraction": "1",
    "lift_off_count": "1",
    "lift_offs": "1",
    "lift_off_fraction": "1",
    "bounces_per_second": "1/s",
    "contact_law_residual": "N",
    "steady_settled": "1",
    "steady_verdict": "",
    "steady_decay_rate": "1/s",
    "steady_periods": "1",
    "steady_period_change": "1",
    "steady_state_from": "s",
    "steady_part_from": "s",
    "rop_mean": "m/s",
    "rop_static": "m/s",
    "rop_feed_rate": "m/s",
    "rop_reduction_percent": "%",
    "drilled_depth": "m",
    "failure": "",
}


def summary_unit(name: str) -> str:
    """The units of summary attribute ``name`` ("" when not known or text)."""
    if name in _EXACT:
        return _EXACT[name]
    if name.endswith("_percent"):
        return "%"
    if name.startswith("peak_acceleration_"):
        return "m/s^2"
    if name.startswith("steady_contact_wob_"):
        return "N"
    if name.startswith("steady_"):
        body = name[len("steady_"):]
        for series in sorted(_SERIES, key=len, reverse=True):
            if body.startswith(series + "_"):
                return "rad" if body.endswith("_phase") else _SERIES[series]
    for force in ("hook_load_scenario1_", "hook_load_scenario2_", "hook_load_", "wob_"):
        if name.startswith(force):
            return "N"
    return ""
