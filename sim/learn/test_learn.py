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


def check_channels():
    import torch
    # model.channels sets the hidden convolutions; the default is the shipped net.
    default = train.build_net(256, 0.0)
    assert [m.out_channels for m in default if isinstance(m, torch.nn.Conv2d)] == \
        train.DEFAULT_CHANNELS + [256]
    wide = train.build_net(256, 0.0, [8, 24, 24, 24, 32])
    convs = [m for m in wide if isinstance(m, torch.nn.Conv2d)]
    assert [m.out_channels for m in convs] == [8, 24, 24, 24, 32, 256]
    assert [m.in_channels for m in convs] == [1, 8, 24, 24, 24, 32]
    assert tuple(wide(torch.zeros(1, 1, 64, 64)).shape) == (1, 256, 16, 16)
    assert train.receptive_field(wide) == train.receptive_field(default)
    # MACs follow the channels: the 1x1 head alone at stride 4 is c[4] x 256 per cell.
    m16 = train.net_macs(256)
    m_head32 = train.net_macs(256, channels=[8, 16, 16, 16, 32])
    assert m_head32 - m16 == 64 * 64 * (16 * 16 * 9 + 16 * 256), (m16, m_head32)
    for bad in ([8, 16, 16, 16], [8, 16, 16, 16, 0], [8, 16, 16, 16, 2.5], "16"):
        try:
            train.build_net(256, 0.0, bad)
        except SystemExit as e:
            assert "model.channels" in str(e), e
        else:
            raise AssertionError("model.channels %r accepted" % (bad,))


def check_select():
    """finetune.select: best_val_auc keeps the epoch with the highest
    validation-scene AUC (on make_fake_data's tiny set), and validate reports
    that epoch's AUC for the fine-tuned network."""
    import json
    import subprocess
    import tempfile
    import torch
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([sys.executable, os.path.join(here, "make_fake_data.py"), "--out",
                        os.path.join(d, "data")], check=True, stdout=subprocess.DEVNULL)
        cfg = os.path.join(d, "cfg.yaml")
        with open(cfg, "w") as f:
            f.write("threads: 1\npretrain:\n  epochs: 4\n  crop: 32\n"
                    "finetune:\n  epochs: 8\n  lr: 0.01\n  select: best_val_auc\n"
                    "validate:\n  min_rows: 4\n  min_per_class: 1\n  bootstrap: 0\n")
        subprocess.run([sys.executable, os.path.join(here, "train.py"), "--data",
                        os.path.join(d, "data"), "--out", os.path.join(d, "train"), "--config",
                        cfg], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ft = torch.load(os.path.join(d, "train", "finetune.pt"))
        aucs = [h["val_auc"] for h in ft["history"]]
        assert len(aucs) == 8 and all(a is not None for a in aucs), aucs
        assert ft["selected_epoch"] == int(np.argmax(aucs)) + 1, (ft["selected_epoch"], aucs)
        with open(os.path.join(d, "train", "validation.json")) as f:
            got = json.load(f)["sets"]["val_scenes"]["all"]["learned"]["roc_auc"]
        assert abs(got - max(aucs)) < 1e-9, (got, aucs)
        # A bad value is an error naming the key.
        with open(cfg, "w") as f:
            f.write("finetune:\n  select: best\n")
        r = subprocess.run([sys.executable, os.path.join(here, "train.py"), "--data",
                            os.path.join(d, "data"), "--out", os.path.join(d, "bad"),
                            "--config", cfg], capture_output=True, text=True)
        assert r.returncode != 0 and "finetune.select" in r.stderr, r.stderr[-500:]


def read_sidecar(path):
    with open(path) as f:
        return train.load_yaml_text(f.read())


def check_export_combine():
    """export.combine: mean writes network.combine mean with its weight, the
    calibration and validation.mean; a residual fine-tuned network exports as
    combine residual without a calibration, its median correction at the
    training labels folded out (so ~0 after the export)."""
    import subprocess
    import tempfile
    import torch
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([sys.executable, os.path.join(here, "make_fake_data.py"), "--out",
                        os.path.join(d, "data")], check=True, stdout=subprocess.DEVNULL)
        common = ("threads: 1\npretrain:\n  epochs: 3\n  crop: 32\nvalidate:\n"
                  "  min_rows: 4\n  min_per_class: 1\n  bootstrap: 0\n")
        runs = {"mean": "finetune:\n  epochs: 1\nexport:\n  model: pretrain\n"
                        "  combine: mean\n  mean_weight: 0.25\n",
                "residual": "finetune:\n  epochs: 3\n  lr: 0.01\n  combine: residual\n"
                            "export:\n  model: finetune\n"}
        for name, extra in runs.items():
            cfg = os.path.join(d, name + ".yaml")
            with open(cfg, "w") as f:
                f.write(common + extra)
            out = os.path.join(d, name)
            subprocess.run([sys.executable, os.path.join(here, "train.py"), "--data",
                            os.path.join(d, "data"), "--out", out, "--config", cfg],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            side = read_sidecar(os.path.join(out, "gads-fcq.yaml"))
            net = side["network"]
            if name == "mean":
                assert net["combine"] == "mean" and net["mean_weight"] == 0.25, net
                assert side["calibration"] and len(side["calibration"]["network"]) >= 2
                assert side["validation"]["mean"]["weight"] == 0.25, side["validation"]
                assert side["validation"]["mean"]["val_scenes"]["rows"] > 0
            else:
                assert net["combine"] == "residual" and side["calibration"] is None, net
                # The exported head's median correction at the training labels is 0.
                cfg_d = train.load_config(cfg, False)
                with open(os.path.join(out, "stats.json")) as f:
                    import json
                    ds = train.dataset_from_stats(json.load(f), cfg_d)
                st = torch.load(os.path.join(out, "finetune.pt"))
                n = train.build_net(ds.layout["num_angles"] * ds.layout["num_depths"], 0.0)
                n.load_state_dict(st["model"])
                offset = train.fold_residual_offset(n, ds, torch)
                assert abs(offset - net["residual_offset"]) < 1e-6, (offset, net)
                assert abs(train.fold_residual_offset(n, ds, torch)) < 1e-5
    # A residual fine-tuned network cannot also be exported as a mean.
    with tempfile.NamedTemporaryFile("w", suffix=".yaml") as f:
        f.write("finetune:\n  combine: residual\nexport:\n  model: finetune\n"
                "  combine: mean\n")
        f.flush()
        try:
            train.load_config(f.name, False)
        except SystemExit as e:
            assert "export.combine" in str(e), e
        else:
            raise AssertionError("residual + export.combine mean accepted")


def check_label_offset():
    # The constant of a residual model: the maximum-likelihood b of
    # sigmoid(logit(q) + b), recovered from outcomes drawn with b = 2.
    rng = np.random.default_rng(3)
    q = rng.uniform(0.05, 0.9, 20000)
    p = 1.0 / (1.0 + np.exp(-(np.log(q / (1 - q)) + 2.0)))
    y = rng.random(q.size) < p
    b = train.label_offset([{"analytic_quality": a, "success": int(s)} for a, s in zip(q, y)])
    assert abs(b - 2.0) < 0.1, b
    assert train.label_offset([]) == 0.0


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
    for f in (check_normalise, check_metrics, check_yaml, check_layout, check_channels,
              check_select, check_export_combine, check_label_offset,
              check_calibration):
        f()
        print("ok", f.__name__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
