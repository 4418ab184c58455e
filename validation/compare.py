"""Compares two bitbounce HDF5 files object by object, independently of bitbounce's
own reader: the same groups and datasets, every dataset with the same dtype, shape
and bytes (so NaNs must match bit for bit), every object with the same attributes.
Attributes named in --ignore (e.g. timing) are left out. Exit 1 listing differences.

    python3 validation/compare.py A.h5 B.h5 [--ignore NAME ...]
"""
import argparse
import sys

import h5py
import numpy as np


def objects(f):
    found = {"/": f["/"]}
    f.visititems(lambda name, obj: found.__setitem__("/" + name, obj))
    return found


def attrs(obj, ignore):
    return {k: v for k, v in obj.attrs.items() if k not in ignore}


def same_attr(x, y):
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        return np.asarray(x).tobytes() == np.asarray(y).tobytes()
    if isinstance(x, (float, np.floating)) and isinstance(y, (float, np.floating)):
        return np.float64(x).tobytes() == np.float64(y).tobytes()
    return type(x) == type(y) and x == y


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--ignore", nargs="*", default=[])
    args = parser.parse_args()
    ignore = set(args.ignore)
    diffs = []
    with h5py.File(args.a, "r") as fa, h5py.File(args.b, "r") as fb:
        oa, ob = objects(fa), objects(fb)
        for name in sorted(set(oa) ^ set(ob)):
            diffs.append(f"{name}: only in {args.a if name in oa else args.b}")
        datasets = 0
        for name in sorted(set(oa) & set(ob)):
            x, y = oa[name], ob[name]
            if isinstance(x, h5py.Dataset) != isinstance(y, h5py.Dataset):
                diffs.append(f"{name}: a dataset in one file, a group in the other")
                continue
            if isinstance(x, h5py.Dataset):
                datasets += 1
                if x.dtype != y.dtype or x.shape != y.shape:
                    diffs.append(f"{name}: {x.dtype}{x.shape} vs {y.dtype}{y.shape}")
                elif x[()].tobytes() != y[()].tobytes():
                    n = int(np.sum(x[()].view(np.uint8) != y[()].view(np.uint8)))
                    diffs.append(f"{name}: values differ ({n} bytes)")
            ax, ay = attrs(x, ignore), attrs(y, ignore)
            for key in sorted(set(ax) ^ set(ay)):
                diffs.append(f"{name}: attribute {key} only in {args.a if key in ax else args.b}")
            for key in sorted(set(ax) & set(ay)):
                if not same_attr(ax[key], ay[key]):
                    diffs.append(f"{name}: attribute {key}: {ax[key]!r} vs {ay[key]!r}")
    if diffs:
        print(f"{args.a} and {args.b} differ:", *diffs, sep="\n  ")
        sys.exit(1)
    print(f"identical: {datasets} datasets and {len(oa)} objects' attributes")


if __name__ == "__main__":
    main()
