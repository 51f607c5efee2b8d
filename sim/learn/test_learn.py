#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Unit checks of sim/learn/train.py's pieces the C++ side depends on
(normalisation, metrics, YAML emitter, channel layout). Exit 0 on success.
Usage: python3 sim/learn/test_learn.py"""

import itertools
import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import train  # noqa: E402


def normalise_reference(depth, scale, clip):
    """Element-by-element transcription of gads::NormaliseLearnedInput."""
    d = np.asarray(depth, dtype=np.float32)
    buf = sorted(float(x) for x in d.ravel() if x > 0 and math.isfinite(x))
    ref = np.float32(buf[(len(buf) - 1) // 2]) if buf else np.float32(0)
    inv = np.float32(1.0 / scale)
    c = np.float32(clip)
    out = np.empty(d.shape, dtype=np.float32)
    for idx, x in np.ndenumerate(d):
        if x > 0 and math.isfinite(x):
            y = np.float32(np.float32(x - ref) * inv)
            out[idx] = min(max(y, -c), c)
        else:
            out[idx] = c
    return out


def check_normalise():
    rng = np.random.default_rng(0)
    for trial in range(30):
        h, w = rng.integers(1, 9, 2)
        d = rng.uniform(0.3, 1.2, (h, w)).astype(np.float32)
        d[rng.random((h, w)) < 0.3] = 0
        if trial % 5 == 0:
            d[0, 0] = np.nan
        if trial % 7 == 0:
            d[:] = 0  # nothing valid: all +clip
        for scale, clip in ((0.05, 4.0), (0.013, 2.5)):
            a = train.normalise(d, scale, clip)
            b = normalise_reference(d, scale, clip)
            assert a.dtype == np.float32 and np.array_equal(a, b), (trial, a, b)
    # even count: the lower middle value is the reference
    d = np.array([[0.5, 0.7, 0.0, 0.9, 1.1]], dtype=np.float32)
    x = train.normalise(d, 0.1, 100)
    assert abs(x[0, 1]) == 0.0 and x[0, 2] == 100, x
    # top-left multiple-of-stride region, as C++
    assert train.network_input(np.ones((10, 7), np.float32), 4, 0.05, 4).shape == (8, 4)


def auc_brute(s, y):
    pos = [a for a, t in zip(s, y) if t]
    neg = [a for a, t in zip(s, y) if not t]
    tot = sum(1.0 if p > n else 0.5 if p == n else 0.0 for p, n in itertools.product(pos, neg))
    return tot / (len(pos) * len(neg))


def check_metrics():
    rng = np.random.default_rng(1)
    for _ in range(50):
        n = int(rng.integers(2, 40))
        s = np.round(rng.random(n), 1)  # many ties
        y = rng.random(n) < 0.4
        a = train.roc_auc(s, y)
        if y.all() or not y.any():
            assert a is None
        else:
            assert abs(a - auc_brute(s, y)) < 1e-12
    assert train.roc_auc([1, 2, 3], [0, 0, 0]) is None
    s = np.array([0.9, 0.8, 0.8, 0.8, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    y = np.array([1, 1, 0, 0, 0, 0, 0, 0, 0, 0])
    assert train.precision_at(s, y, 0.1) == 1.0
    # top 20%: 0.9 (success) + one of three tied 0.8 (1/3 success expected)
    assert abs(train.precision_at(s, y, 0.2) - (1 + 1 / 3) / 2) < 1e-12


def check_yaml():
    obj = {"format": train.FORMAT, "a": {"b": [1, 2.5, "x"], "c": 3e-05, "d": None,
                                         "e": True, "f": [{"g": 1, "h": {"i": "j: k"}}]},
           "empty": {}, "l": []}
    text = train.to_yaml(obj)
    try:
        import yaml
    except ImportError:
        return
    back = yaml.safe_load(text)
    assert back == obj, (back, text)


def check_layout():
    # analytic [V, h, w, L, K] -> channel a*K + k
    L, K = 3, 2
    a = np.arange(1 * 2 * 2 * L * K).reshape(1, 2, 2, L, K)
    ch = a.reshape(1, 2, 2, L * K).transpose(0, 3, 1, 2)
    for r, c, aa, k in itertools.product(range(2), range(2), range(L), range(K)):
        assert ch[0, aa * K + k, r, c] == a[0, r, c, aa, k]
    import torch
    net = train.build_net(L * K, 0.0)
    for hw in ((64, 64), (32, 48), (4, 8)):
        out = net(torch.zeros(1, 1, *hw))
        assert tuple(out.shape) == (1, L * K, hw[0] // 4, hw[1] // 4), out.shape
    assert train.net_macs(256) < 55e6


def check_calibration():
    rng = np.random.default_rng(1)
    analytic = rng.beta(2, 5, 20000) * 0.9 + 0.004    # in (0, 1)
    network = np.clip(0.7 * analytic + rng.normal(0, 0.02, analytic.size), 1e-6, 1)  # shrunk
    kx, ky = train.calibration_table(network, analytic)
    assert all(b > a for a, b in zip(kx, kx[1:])), "network knots strictly increasing"
    assert all(b >= a for a, b in zip(ky, ky[1:])), "analytic knots non-decreasing"
    assert ky[0] > 0 and 0 <= kx[0] and kx[-1] <= 1 and ky[-1] <= 1
    mapped = train.apply_calibration(network, kx, ky)
    for p in (0.1, 0.5, 0.9, 0.99):  # the network's p-quantile lands on the analytic one
        assert abs(np.quantile(mapped, p) - np.quantile(analytic, p)) < 0.01, p
    order = np.argsort(network)
    assert np.all(np.diff(mapped[order]) >= -1e-12), "the ranking is the network's"
    # Beyond the knots: the end values (gads::LearnedCalibration::Apply).
    assert train.apply_calibration(0.0, kx, ky) == ky[0] or kx[0] == 0.0
    assert train.apply_calibration(1.0, kx, ky) == ky[-1]
    # Ties in the network's quantiles collapse into one knot.
    kx2, ky2 = train.calibration_table(np.r_[np.zeros(5000), network], np.r_[analytic[:5000],
                                                                            analytic])
    assert all(b > a for a, b in zip(kx2, kx2[1:]))


def main():
    import torch
    torch.set_num_threads(1)
    for f in (check_normalise, check_metrics, check_yaml, check_layout, check_calibration):
        f()
        print("ok", f.__name__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
