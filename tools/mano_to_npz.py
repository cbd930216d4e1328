#!/usr/bin/env python3
"""Convert the official MANO pickle (MANO_RIGHT.pkl / MANO_LEFT.pkl) to gears' hand file.

MANO (https://mano.is.tue.mpg.de) is licensed; gears does not ship it. Download it there,
accept the licence, then run:

    /usr/bin/python3 tools/mano_to_npz.py MANO_RIGHT.pkl -o mano_right.npz

The pickle references chumpy's Ch class and scipy.sparse's csc_matrix. This script needs only
Python 3 and numpy: a custom Unpickler maps those classes to small stand-ins that keep their
state, and the arrays are read from that state. The output follows DESIGN §4 (MANO layout plus
tip_vertex_ids and side) and loads with gears' HandModel::load.
"""

import argparse
import os
import pickle
import sys

import numpy as np

# MANO's fingertip vertices: thumb, index, middle, ring, pinky.
MANO_TIP_VERTEX_IDS = [744, 320, 443, 554, 671]


class _Stub:
    """Stand-in for a chumpy or scipy object: records the constructor arguments and state."""

    def __init__(self, *args, **kwargs):
        self._args = args
        self._kwargs = kwargs
        self._state = None

    def __setstate__(self, state):
        self._state = state

    # Python 2 pickles of new-style classes may call __reduce__-style __new__.
    @classmethod
    def _new(cls, *args):
        obj = cls.__new__(cls)
        obj._args, obj._kwargs, obj._state = args, {}, None
        return obj


class ChumpyStub(_Stub):
    kind = "chumpy"


class CscStub(_Stub):
    kind = "csc"


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module.startswith("chumpy"):
            return ChumpyStub
        if module.startswith("scipy.sparse"):
            if "csc" in name or "csr" in name or "matrix" in name:
                stub = type(name, (CscStub,), {"fmt": "csr" if "csr" in name else "csc"})
                return stub
            return CscStub
        if module == "numpy.core.multiarray" or module == "numpy.core._multiarray_umath":
            module = "numpy._core.multiarray" if hasattr(np, "_core") else "numpy.core.multiarray"
        if module.startswith("numpy.core") and hasattr(np, "_core"):
            module = "numpy._core" + module[len("numpy.core"):]
        return super().find_class(module, name)


def _state_dict(obj):
    state = obj._state
    if isinstance(state, tuple) and len(state) == 2 and isinstance(state[1], dict):
        state = state[1]  # (dict, slots) form
    if state is None:
        state = {}
    if not isinstance(state, dict):
        raise ValueError("unexpected pickled state of type %s" % type(state).__name__)
    return {k.decode("latin1") if isinstance(k, bytes) else k: v for k, v in state.items()}


def to_array(value, key):
    """A numpy array from a plain array, a chumpy stand-in or a sparse-matrix stand-in."""
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, CscStub):
        s = _state_dict(value)
        shape = s.get("_shape", s.get("shape"))
        data, indices, indptr = (np.asarray(s[k]) for k in ("data", "indices", "indptr"))
        if shape is None:
            raise ValueError("%s: sparse matrix without a shape" % key)
        rows, cols = int(shape[0]), int(shape[1])
        dense = np.zeros((rows, cols), dtype=np.float64)
        fmt = getattr(value, "fmt", "csc")
        if s.get("format") in ("csr", b"csr"):
            fmt = "csr"
        outer = cols if fmt == "csc" else rows
        for o in range(outer):
            for p in range(int(indptr[o]), int(indptr[o + 1])):
                if fmt == "csc":
                    dense[int(indices[p]), o] += data[p]
                else:
                    dense[o, int(indices[p])] += data[p]
        return dense
    if isinstance(value, ChumpyStub):
        s = _state_dict(value)
        for k in ("x", "a", "r"):
            if k in s and isinstance(s[k], np.ndarray):
                return s[k]
        for v in s.values():  # any array-valued state entry
            if isinstance(v, np.ndarray):
                return v
        raise ValueError("%s: chumpy object without an array in its state" % key)
    return np.asarray(value)


def load_mano(path):
    with open(path, "rb") as f:
        data = _Unpickler(f, encoding="latin1").load()
    if not isinstance(data, dict):
        raise ValueError("expected a dict of arrays, got %s" % type(data).__name__)
    return {k.decode("latin1") if isinstance(k, bytes) else k: v for k, v in data.items()}


def convert(src, side=None, tip_vertex_ids=None):
    """DESIGN §4 arrays from MANO's pickled dict."""
    required = ["v_template", "f", "J_regressor", "weights", "posedirs", "shapedirs", "kintree_table"]
    missing = [k for k in required if k not in src]
    if missing:
        raise ValueError("missing keys %s (keys present: %s)" % (missing, sorted(src)))
    out = {}
    v = to_array(src["v_template"], "v_template").astype(np.float32)
    V = v.shape[0]
    if v.shape != (V, 3):
        raise ValueError("v_template has shape %s, expected (V,3)" % (v.shape,))
    out["v_template"] = v
    out["f"] = to_array(src["f"], "f").astype(np.int64).astype(np.int32)
    out["J_regressor"] = to_array(src["J_regressor"], "J_regressor").astype(np.float32)
    out["weights"] = to_array(src["weights"], "weights").astype(np.float32)
    out["posedirs"] = to_array(src["posedirs"], "posedirs").astype(np.float32)
    out["shapedirs"] = to_array(src["shapedirs"], "shapedirs").astype(np.float32)
    kin = to_array(src["kintree_table"], "kintree_table").astype(np.int64)
    if kin.ndim != 2 or kin.shape[0] != 2:
        raise ValueError("kintree_table has shape %s, expected (2, 16)" % (kin.shape,))
    # MANO stores the root's parent as uint32 max; gears writes -1.
    kin[0, kin[0] >= kin.shape[1]] = -1
    kin[0, 0] = -1
    out["kintree_table"] = kin
    for key in ("hands_components", "hands_mean"):
        if key in src:
            out[key] = to_array(src[key], key).astype(np.float32)
    tips = MANO_TIP_VERTEX_IDS if tip_vertex_ids is None else list(tip_vertex_ids)
    if len(tips) != 5 or min(tips) < 0 or max(tips) >= V:
        raise ValueError("tip vertex ids %s do not fit a %d-vertex hand; %s" % (
            tips, V, "give ids below %d" % V if tip_vertex_ids is not None else "pass --tip-ids"))
    out["tip_vertex_ids"] = np.asarray(tips, dtype=np.int32)
    out["side"] = np.array(side or "right")
    expected = {
        "f": (None, 3), "J_regressor": (16, V), "weights": (V, 16), "posedirs": (V, 3, 135),
        "shapedirs": (V, 3, None), "kintree_table": (2, 16),
        "hands_components": (None, 45), "hands_mean": (45,),
    }
    for key, shape in expected.items():
        if key not in out:
            continue  # the optional PCA keys
        got = out[key].shape
        if len(got) != len(shape) or any(s is not None and s != g for s, g in zip(shape, got)):
            raise ValueError("%s has shape %s, expected %s" % (key, got, shape))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pkl", help="MANO_RIGHT.pkl or MANO_LEFT.pkl")
    ap.add_argument("-o", "--output", required=True, help="output .npz (DESIGN §4 hand file)")
    ap.add_argument("--side", choices=["right", "left"],
                    help="hand side (default: from the file name, else right)")
    ap.add_argument("--tip-ids", type=int, nargs=5, metavar="ID",
                    help="fingertip vertices thumb index middle ring pinky (default MANO's)")
    args = ap.parse_args(argv)
    if not args.output.endswith(".npz"):
        ap.error("-o %s: a hand file ends in .npz" % args.output)
    out_dir = os.path.dirname(os.path.abspath(args.output))
    if os.path.isdir(args.output) or not os.path.isdir(out_dir):
        ap.error("cannot write %s: %s" % (args.output, "it is a folder" if os.path.isdir(args.output)
                                          else "folder %s does not exist" % out_dir))
    side = args.side
    if side is None:
        name = os.path.basename(args.pkl).upper()
        side = "left" if "LEFT" in name else "right"
    try:
        out = convert(load_mano(args.pkl), side, args.tip_ids)
    except (OSError, ValueError, KeyError, IndexError, EOFError, pickle.UnpicklingError) as e:
        what = "the file ends early (empty or cut short)" if isinstance(e, EOFError) else e
        print("error: %s: %s" % (args.pkl, what), file=sys.stderr)
        return 2
    tmp = args.output + ".tmp.npz"
    np.savez_compressed(tmp, **out)  # written whole, then renamed (atomic)
    os.replace(tmp, args.output)
    print("wrote %s: %d vertices, %d faces, %d shape components, side %s"
          % (args.output, out["v_template"].shape[0], out["f"].shape[0],
             out["shapedirs"].shape[2], side))
    return 0


if __name__ == "__main__":
    sys.exit(main())
