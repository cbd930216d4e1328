"""Writes a pickle in the official MANO structure from a gears hand file, for the converter
test: chumpy.ch.Ch and scipy.sparse.csc.csc_matrix objects as MANO's pickle holds them
(fake classes registered in sys.modules only while writing), Python 2-style protocol 2.

usage: fake_mano_pickle.py HAND.npz OUT.pkl
"""
import pickle
import sys
import types

import numpy as np


def fake_module(name, cls_name):
    parts = name.split(".")
    for i in range(1, len(parts) + 1):
        mod = ".".join(parts[:i])
        sys.modules.setdefault(mod, types.ModuleType(mod))
    cls = type(cls_name, (object,), {"__module__": name})
    setattr(sys.modules[name], cls_name, cls)
    return cls


Ch = fake_module("chumpy.ch", "Ch")
csc_matrix = fake_module("scipy.sparse.csc", "csc_matrix")


def ch(array):
    obj = Ch()
    # chumpy keeps the value in `x`, next to bookkeeping the converter must ignore.
    obj.__dict__.update({"x": np.asarray(array, dtype=np.float64), "_dirty_vars": set(),
                         "_itr": None, "_parents": {}, "_cache": {"r": None}})
    return obj


def csc(dense):
    dense = np.asarray(dense, dtype=np.float64)
    data, indices, indptr = [], [], [0]
    for c in range(dense.shape[1]):
        rows = np.nonzero(dense[:, c])[0]
        data.extend(dense[rows, c])
        indices.extend(rows)
        indptr.append(len(data))
    obj = csc_matrix()
    obj.__dict__.update({"_shape": dense.shape, "maxprint": 50, "format": "csc",
                         "data": np.asarray(data), "indices": np.asarray(indices, dtype=np.int32),
                         "indptr": np.asarray(indptr, dtype=np.int32)})
    return obj


def main():
    hand = np.load(sys.argv[1])
    V = hand["v_template"].shape[0]
    kin = hand["kintree_table"].astype(np.int64)
    kin[0, 0] = 4294967295  # MANO's root parent
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.standard_normal((45, 45)))
    mano = {
        "hands_components": q,
        "f": hand["f"].astype(np.uint32),
        "J_regressor": csc(hand["J_regressor"]),
        "kintree_table": kin.astype(np.uint32),
        "J": hand["J_regressor"].astype(np.float64) @ hand["v_template"].astype(np.float64),
        "bs_style": "lbs",
        "hands_coeffs": rng.standard_normal((10, 45)),
        "weights": hand["weights"].astype(np.float64),
        "posedirs": hand["posedirs"].astype(np.float64),
        "hands_mean": rng.standard_normal(45) * 0.1,
        "v_template": hand["v_template"].astype(np.float64),
        "shapedirs": ch(hand["shapedirs"].reshape(V, 3, -1)),
        "bs_type": "lrotmin",
    }
    with open(sys.argv[2], "wb") as f:
        pickle.dump(mano, f, protocol=2)
    np.save(sys.argv[2] + ".components.npy", q.astype(np.float32))


if __name__ == "__main__":
    main()
