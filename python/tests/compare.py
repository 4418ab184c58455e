"""An independent reader (h5py) for the bit-for-bit checks: what the CLI
wrote, compared with what the package returns, value by value (the f64
bits, so -0.0 and NaN payloads count too)."""

from __future__ import annotations

import math

import h5py
import numpy as np


def walk(path) -> tuple[dict, dict]:
    """Every dataset (as float64, except /restart) and every attribute of a file, read with h5py."""
    datasets, attributes = {}, {}
    with h5py.File(path, "r") as f:
        attributes["/"] = dict(f.attrs)

        def visit(name, obj):
            key = "/" + name
            if key == "/restart" or key.startswith("/restart/"):
                return
            attributes[key] = dict(obj.attrs)
            if isinstance(obj, h5py.Dataset):
                datasets[key] = np.asarray(obj[()], dtype=np.float64)

        f.visititems(visit)
    return datasets, attributes


def same_value(a, b) -> bool:
    if isinstance(a, bytes):
        a = a.decode()
    if isinstance(b, bytes):
        b = b.decode()
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    a, b = float(a), float(b)
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))


def differences(path, file) -> list[str]:
    """What differs between the HDF5 file at `path` (h5py) and a bitbounce File/Run."""
    datasets, attributes = walk(path)
    found = []
    if sorted(datasets) != file.keys():
        found.append(f"datasets: file {sorted(datasets)} vs package {file.keys()}")
    for key, values in datasets.items():
        if key not in file:
            continue
        ours = file[key]
        if ours.dtype != np.float64:
            found.append(f"{key}: dtype {ours.dtype}")
        if ours.shape != values.shape or not np.array_equal(ours.view(np.uint64), values.view(np.uint64)):
            found.append(f"{key}: values differ")
    for key, attrs in attributes.items():
        ours = file.attributes(key)
        if sorted(ours) != sorted(attrs):
            found.append(f"{key}: attribute names {sorted(attrs)} vs {sorted(ours)}")
            continue
        for name, value in attrs.items():
            if not same_value(value, ours[name]):
                found.append(f"{key}.{name}: {value!r} vs {ours[name]!r}")
    return found
