"""Compares two bitbounce HDF5 files bit for bit, the way a user reads them
(h5py): the same objects, every dataset's dtype, shape and bytes, and every
attribute of every object and of the root (floats by their bits, NaN equal
to NaN). Exit 0 and "EQUAL", or exit 1 and the differences."""
import sys

import h5py
import numpy as np


def objects(f):
    found = {"/": f}
    f.visititems(lambda name, obj: found.__setitem__(name, obj))
    return found


def same_value(x, y):
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype.kind in "fc" and y.dtype.kind in "fc":
        return x.shape == y.shape and x.tobytes() == y.tobytes()
    return x.shape == y.shape and bool(np.all(x == y))


def main(a_path, b_path):
    a, b = h5py.File(a_path, "r"), h5py.File(b_path, "r")
    oa, ob = objects(a), objects(b)
    bad = [f"only in one file: {sorted(set(oa) ^ set(ob))}"] if set(oa) != set(ob) else []
    for name in sorted(set(oa) & set(ob)):
        x, y = oa[name], ob[name]
        if isinstance(x, h5py.Dataset) != isinstance(y, h5py.Dataset):
            bad.append(f"{name}: a dataset in one file only")
            continue
        if isinstance(x, h5py.Dataset):
            if x.dtype != y.dtype or x.shape != y.shape or x[()].tobytes() != y[()].tobytes():
                bad.append(f"{name}: {x.dtype}{x.shape} vs {y.dtype}{y.shape}, data differ")
        for key in sorted(set(x.attrs) | set(y.attrs)):
            if key not in x.attrs or key not in y.attrs:
                bad.append(f"{name} attribute {key}: in one file only")
            elif not same_value(x.attrs[key], y.attrs[key]):
                bad.append(f"{name} attribute {key}: {x.attrs[key]!r} vs {y.attrs[key]!r}")
    if bad:
        print("\n".join(bad[:20]))
        sys.exit(1)
    print("EQUAL")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
