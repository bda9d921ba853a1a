"""NumPy kernels for tools/verify_run.py that give, element by element, the very floats its
pure-Python code computes (bit for bit), so that vectorising a loop changes no figure.

Why they agree bit for bit:
- +, -, *, /, sqrt and abs are correctly rounded IEEE 754 operations in both (neither fuses a
  multiply and an add), so elementwise they agree when the operations and their order agree;
  every kernel below spells out the order the Python code uses ((a + b) + c, not a pairwise sum).
- Python's `x ** y` on floats and `math.atan2` call the C library's pow and atan2. NumPy calls the
  same functions in its baseline loops, but on AVX-512 machines it dispatches arctan2 and power to
  its own SIMD routines (a few ulp apart), and it turns `power(x, 2.0)` with a scalar exponent
  into x * x (which the C library's pow(x, 2.0) is not always). So this module imports NumPy with
  the AVX-512 dispatch targets disabled (NPY_DISABLE_CPU_FEATURES, restored afterwards) and always
  passes pow an exponent array, never a scalar.
- Sums: Python's built-in sum() (plain left-to-right before 3.12, Neumaier-compensated from 3.12)
  and running `acc += x` loops are reproduced in their order (np.add.accumulate is sequential by
  definition), never with np.sum (pairwise).
An import-time self-test compares the kernels with math on a fixed probe; if they differ (an
unexpected NumPy build, or NumPy imported earlier with its AVX-512 loops on), importing this
module raises ImportError and verify_run.py keeps its pure-Python loops.
"""

import math
import os
import sys

_AVX512 = "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_KNL AVX512_KNM"

if "numpy" not in sys.modules:
    _saved = os.environ.get("NPY_DISABLE_CPU_FEATURES")
    os.environ["NPY_DISABLE_CPU_FEATURES"] = ((_saved + " ") if _saved else "") + _AVX512
    try:
        import numpy as np
    finally:
        if _saved is None:
            del os.environ["NPY_DISABLE_CPU_FEATURES"]
        else:
            os.environ["NPY_DISABLE_CPU_FEATURES"] = _saved
else:
    import numpy as np

_NEUMAIER = sum([1.0, 1e100, 1.0, -1e100]) == 2.0  # Python >= 3.12 compensates float sums


def pow_(x, y):
    """Python's x ** y for float arrays x and a float y (the C library's pow, elementwise)."""
    x = np.asarray(x, dtype=np.float64)
    return np.power(x, np.full(x.shape, float(y)))


def sq(x):
    """Python's x ** 2 (pow(x, 2.0), not x * x)."""
    return pow_(x, 2.0)


def dist(dx, dy, dz):
    """verify_run.dist from the differences p - q: sqrt((dx ** 2 + dy ** 2) + dz ** 2)."""
    return np.sqrt(sq(dx) + sq(dy) + sq(dz))


def alpha(dx, dy, dz):
    """verify_run.alpha from the differences p - q: atan2(sqrt(dy * dy + dz * dz), dx)."""
    return np.arctan2(np.sqrt(dy * dy + dz * dz), dx)


def column_sums(w):
    """[sum(w[:, j]) for each column j] with Python's built-in sum (start 0, in row order)."""
    w = np.asarray(w, dtype=np.float64)
    if w.shape[0] == 0:
        return np.zeros(w.shape[1:])
    f = 0.0 + w[0]  # sum() starts from the int 0: 0 + w0 (turns -0.0 into 0.0, as Python does)
    if not _NEUMAIER:
        return np.add.accumulate(np.concatenate([f[None], w[1:]]), axis=0)[-1]
    c = np.zeros_like(f)
    for x in w[1:]:
        t = f + x
        c += np.where(np.abs(f) >= np.abs(x), (f - t) + x, (x - t) + f)
        f = t
    return np.where((c != 0.0) & np.isfinite(c), f + c, f)


def running_sum(acc, values):
    """The float `acc` after `for x in values: acc += x` (values flattened in C order)."""
    v = np.asarray(values, dtype=np.float64).ravel()
    if v.size == 0:
        return acc
    return float(np.add.accumulate(np.concatenate([[acc], v]))[-1])


def running_row_sums(acc, values):
    """For each row r: acc[r] after `for x in values[r]: acc[r] += x`."""
    acc = np.asarray(acc, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if v.shape[1] == 0:
        return acc.copy()
    return np.add.accumulate(np.concatenate([acc[:, None], v], axis=1), axis=1)[:, -1]


def pair_min_distance(a0, a1, b0, b1):
    """verify_world.pair_min_distance over arrays of pairs: a0, a1, b0, b1 are (..., 3)."""
    d0 = [a0[..., i] - b0[..., i] for i in range(3)]
    dv = [(a1[..., i] - b1[..., i]) - d0[i] for i in range(3)]
    vv = ((0.0 + dv[0] * dv[0]) + dv[1] * dv[1]) + dv[2] * dv[2]
    dot = ((0.0 + d0[0] * dv[0]) + d0[1] * dv[1]) + d0[2] * dv[2]
    with np.errstate(divide="ignore", invalid="ignore"):
        r = -dot / vv
    r = np.where(r < 1.0, r, 1.0)  # min(1.0, r)
    r = np.where(r > 0.0, r, 0.0)  # max(0.0, r)
    s = np.where(vv == 0.0, 0.0, r)
    return np.sqrt(((0.0 + sq(d0[0] + s * dv[0])) + sq(d0[1] + s * dv[1])) + sq(d0[2] + s * dv[2]))


def box_gaps(lo, hi, rows):
    """Distances between the axis-aligned boxes [lo, hi] (N x 3) of the UAVs in `rows` and of
    every UAV (len(rows) x N): a lower bound on their distance anywhere in the boxes."""
    g = np.maximum(np.maximum(lo[rows, None, :] - hi[None, :, :], lo[None, :, :] - hi[rows, None, :]), 0.0)
    return np.sqrt((g * g).sum(axis=2))


def close_pairs(lo, hi, radius, chunk=512):
    """Index arrays (i, g), i > g, of the UAV pairs whose boxes lie within `radius` of each other
    (every other pair is farther apart than `radius` everywhere in the boxes)."""
    n = lo.shape[0]
    ii, gg = [], []
    for start in range(0, n, chunk):
        rows = np.arange(start, min(n, start + chunk))
        near = box_gaps(lo, hi, rows) <= radius
        near &= np.arange(n)[None, :] < rows[:, None]
        r, g = np.nonzero(near)
        ii.append(rows[r])
        gg.append(g)
    if not ii:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate(ii), np.concatenate(gg)


def lower_pairs(n):
    """All index pairs (i, g), g < i, in the order `for i: for g in range(i)`."""
    i, g = np.tril_indices(n, -1)
    return i, g


# --- the self-test -------------------------------------------------------------------------------


def _self_test():
    rng = np.random.default_rng(20260101)
    x = np.concatenate([rng.uniform(-3e4, 3e4, 12000), rng.uniform(-50.0, 50.0, 4000),
                        np.exp(rng.uniform(-20.0, 20.0, 4000))])
    y = np.concatenate([rng.uniform(-3e4, 3e4, 12000), rng.uniform(-50.0, 50.0, 4000),
                        -np.exp(rng.uniform(-20.0, 20.0, 4000))])
    pos = np.abs(x) + 1e-3
    xl, yl, pl = x.tolist(), y.tolist(), pos.tolist()

    def same(got, want):
        return np.array_equal(np.asarray(got, dtype=np.float64).view(np.int64),
                              np.asarray(want, dtype=np.float64).view(np.int64))

    checks = [
        same(sq(x), [v ** 2 for v in xl]),
        same(pow_(pos, 2.0), [v ** 2.0 for v in pl]),
        same(pow_(pos, 2.7), [v ** 2.7 for v in pl]),
        same(pow_(pos, 3), [v ** 3 for v in pl]),
        same(np.arctan2(pos, y), [math.atan2(a, b) for a, b in zip(pl, yl)]),
        same(np.sqrt(pos), [math.sqrt(v) for v in pl]),
    ]
    w = pos.reshape(-1, 40)
    checks.append(same(column_sums(w), [sum(w[:, j].tolist()) for j in range(w.shape[1])]))
    acc = 0.1
    for v in xl[:5000]:
        acc += v
    checks.append(running_sum(0.1, x[:5000]) == acc)
    if not all(checks):
        raise ImportError("NumPy's floating-point kernels differ from Python's here: verify_run.py "
                          "keeps its pure-Python loops")


_self_test()
