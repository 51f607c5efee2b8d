#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Training stage of the learned grasp-quality model (docs: sim/learn/README.md).

Reads what `gads-datagen` writes (contract: the learned-model data/model
contract), distils the analytic model into the fully convolutional network,
fine-tunes it on executed-grasp outcomes, validates it on held-out scenes and
held-out objects, and exports ONNX + sidecar YAML + a reference pair for the
C++ LearnedQualityModel (OpenCV DNN).

Stages (each skipped when its output exists; training stages resume from
their per-epoch checkpoint in OUTDIR/checkpoints/):
  stats     -> OUTDIR/stats.json
  pretrain  -> OUTDIR/pretrain.pt
  finetune  -> OUTDIR/finetune.pt
  validate  -> OUTDIR/validation.json
  export    -> <stem>.onnx, <stem>.yaml, <stem>.reference_{input,output}.npy
"""

import argparse
import copy
import csv
import datetime
import hashlib
import json
import math
import os
import re
import sys
import time

import numpy as np

FORMAT = "gads-learned-quality-model/1"
STRIDE = 4  # the architecture's total stride; the data layout must use it
LABEL_COLUMNS = ["unit", "condition", "scene", "view", "source", "row", "col", "angle_bin",
                 "depth_bin", "analytic_quality", "outcome", "blocked", "target"]
OUTCOMES = ["success", "closed_on_nothing", "slipped_in_lift", "not_lifted",
            "pregrasp_collision"]
STAGES = ["stats", "pretrain", "finetune", "validate", "export"]
# model.channels: the hidden convolutions' output channels (build_net).
DEFAULT_CHANNELS = [8, 16, 16, 16, 16]

# Defaults; train_config.yaml overrides them, its `quick:` section overrides
# those with --quick.
DEFAULTS = {
    "seed": 1,
    "threads": 1,
    "input": {"scale": 0.05, "clip": 4.0},
    "split": {
        "val_scene_modulo": 5,
        "val_scene_remainder": 4,
        "heldout_objects": [],
        # Views carrying a label aimed at a held-out object are kept out of
        # training entirely (distillation too), not just their labels.
        "heldout_exclude_views": True,
        # Units whose scene is unknown (no labels, a name not ending in
        # -<scene>): "drop" keeps them out (no validation-scene leak), "train".
        "unknown_scene_views": "drop",
    },
    "model": {"init_final_bias": -2.0, "channels": list(DEFAULT_CHANNELS)},
    "pretrain": {"epochs": 60, "batch_size": 8, "crop": 128, "crops_per_view": 2,
                 "lr": 0.002, "lr_final": 0.0001, "weight_decay": 0.0, "zero_weight": 0.05,
                 "grad_clip": 5.0, "augment": None},
    # Sensor artefacts added to a training input (the target stays the clean
    # view's analytic quality): see augment_depth. probability 0 = off.
    "augment": {"probability": 0.0, "sigma_0": 0.0005, "sigma_2": 0.002,
                "edge_threshold": 0.01, "edge_dropout": 0.5, "shadow_radius": 3,
                "random_dropout": 0.002},
    "finetune": {"epochs": 30, "batch_size": 4, "crop": 0, "lr": 0.0005, "lr_final": 0.00003,
                 "weight_decay": 0.0, "distill_weight": 0.1, "zero_weight": 0.05,
                 "class_balance": "none", "max_pos_weight": 5.0, "grad_clip": 5.0,
                 "freeze_layers": 0, "augment": None, "select": "last",
                 "combine": "replace", "residual_l2": 0.1},
    "validate": {"top_fractions": [0.1, 0.2], "min_rows": 30, "min_per_class": 5,
                 "bootstrap": 200},
    "export": {"stem": "gads-fcq", "opset": 11, "reference_size": 64, "model": "finetune",
               "calibrate": True, "combine": "replace", "mean_weight": 0.5},
}


# ----------------------------------------------------------------------------
# small utilities


def log(msg):
    print(msg, flush=True)


def now_utc():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def deep_merge(base, over):
    out = copy.deepcopy(base)
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def check_keys(cfg, ref, path=""):
    """Unknown config keys are errors (a typo would silently use a default)."""
    for k, v in cfg.items():
        if k not in ref:
            raise SystemExit("config: unknown key '%s%s'" % (path, k))
        if isinstance(ref[k], dict):
            if not isinstance(v, dict):
                raise SystemExit("config: '%s%s' must be a mapping" % (path, k))
            check_keys(v, ref[k], path + k + ".")


def parse_scalar(s):
    s = s.strip()
    if s == "" or s in ("~", "null"):
        return None
    if s in ("true", "True"):
        return True
    if s in ("false", "False"):
        return False
    if s[0] in "\"'" and s[-1] == s[0]:
        return s[1:-1]
    if s.startswith("[") and s.endswith("]"):
        inner = s[1:-1].strip()
        return [parse_scalar(x) for x in inner.split(",")] if inner else []
    for conv in (int, float):
        try:
            return conv(s)
        except ValueError:
            pass
    return s


def load_yaml_text(text):
    """yaml.safe_load when python3-yaml exists; else a parser of the subset
    train_config.yaml uses (block mappings, scalars, flow lists, comments)."""
    try:
        import yaml
        return yaml.safe_load(text) or {}
    except ImportError:
        pass
    root = {}
    stack = [(-1, root)]
    for raw in text.splitlines():
        line = raw.split(" #")[0].rstrip() if not raw.lstrip().startswith("#") else ""
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        key, _, val = line.strip().partition(":")
        while stack[-1][0] >= indent:
            stack.pop()
        parent = stack[-1][1]
        if val.strip() == "":
            parent[key] = {}
            stack.append((indent, parent[key]))
        else:
            parent[key] = parse_scalar(val)
    return root


def yaml_scalar(v):
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        r = repr(v)
        if "e" in r and "." not in r.split("e")[0]:
            r = r.replace("e", ".0e")  # YAML 1.1 readers (PyYAML) need the dot
        return r
    return json.dumps(str(v))  # a double-quoted YAML string


def to_yaml(obj, indent=0):
    """A tiny block-style YAML emitter (mappings, lists, scalars)."""
    pad = " " * indent
    out = []
    if isinstance(obj, dict):
        if not obj:
            return pad + "{}\n"
        for k, v in obj.items():
            key = str(k)
            if isinstance(v, dict) and v:
                out.append("%s%s:\n%s" % (pad, key, to_yaml(v, indent + 2)))
            elif isinstance(v, (list, tuple)) and v and any(isinstance(x, (dict, list, tuple))
                                                             for x in v):
                out.append("%s%s:\n%s" % (pad, key, to_yaml(list(v), indent + 2)))
            elif isinstance(v, (list, tuple)):
                out.append("%s%s: [%s]\n" % (pad, key, ", ".join(yaml_scalar(x) for x in v)))
            elif isinstance(v, dict):
                out.append("%s%s: {}\n" % (pad, key))
            else:
                out.append("%s%s: %s\n" % (pad, key, yaml_scalar(v)))
        return "".join(out)
    if isinstance(obj, (list, tuple)):
        for v in obj:
            if isinstance(v, (dict, list, tuple)) and v:
                body = to_yaml(v, indent + 2)
                out.append("%s- %s" % (pad, body[indent + 2:]))
            else:
                out.append("%s- %s\n" % (pad, yaml_scalar(v) if not isinstance(v, (dict, list))
                                         else ("{}" if isinstance(v, dict) else "[]")))
        return "".join(out)
    return pad + yaml_scalar(obj) + "\n"


def write_atomic(path, data, mode="w"):
    tmp = path + ".tmp"
    with open(tmp, mode) as f:
        f.write(data)
    os.replace(tmp, path)


def write_json(path, obj):
    write_atomic(path, json.dumps(jsonable(obj), indent=1, sort_keys=False) + "\n")


def jsonable(o):
    if isinstance(o, dict):
        return {str(k): jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [jsonable(v) for v in o]
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, (float, np.floating)):
        f = float(o)
        return f if math.isfinite(f) else None
    if isinstance(o, np.ndarray):
        return jsonable(o.tolist())
    return o


def config_hash(cfg):
    return hashlib.sha256(json.dumps(jsonable(cfg), sort_keys=True).encode()).hexdigest()[:16]


class RunLog:
    def __init__(self, path):
        self.path = path

    def __call__(self, **rec):
        rec = dict({"time": now_utc()}, **rec)
        with open(self.path, "a") as f:
            f.write(json.dumps(jsonable(rec)) + "\n")


# ----------------------------------------------------------------------------
# input normalisation (mirrors gads::NormaliseLearnedInput exactly)


def normalise(depth, scale, clip):
    """The network input of a depth view (metres, 0 = unknown), float32.

    valid = d > 0 (and finite); ref = the median of the valid depths, for an
    even count the LOWER of the two middle values (C++: nth_element at
    (n-1)/2); x = clamp((d - ref) * float(1/scale), -clip, clip) for valid
    pixels, +clip for unknown ones (and everywhere when nothing is valid).
    Float32 arithmetic as in C++."""
    d = np.asarray(depth, dtype=np.float32)
    valid = np.isfinite(d) & (d > 0)
    vals = d[valid]
    ref = np.float32(0.0)
    if vals.size:
        mid = (vals.size - 1) // 2
        ref = np.partition(vals, mid)[mid]
    clip32 = np.float32(clip)
    inv_scale = np.float32(1.0 / float(scale))
    x = np.where(valid, d, ref).astype(np.float32)
    x = np.clip((x - ref) * inv_scale, -clip32, clip32).astype(np.float32)
    x[~valid] = clip32
    return x


def augment_depth(view, rng, aug):
    """A copy of `view` (metres, 0 = unknown) with the artefacts of a real
    sensor and of a re-projected view: Gaussian noise of sigma_0 + sigma_2 d^2
    (the simulator's DepthNoiseConfig model), pixels next to a depth jump of
    more than edge_threshold dropped with probability edge_dropout, the far
    side of each jump dropped over a random 0..shadow_radius px (occlusion
    shadows, as in views re-projected from another camera), and
    random_dropout of all pixels dropped."""
    d = np.array(view, dtype=np.float32, copy=True)
    valid = d > 0
    d[valid] += (rng.standard_normal(int(valid.sum())).astype(np.float32)
                 * (aug["sigma_0"] + aug["sigma_2"] * d[valid] ** 2).astype(np.float32))
    # Depth jumps to the right and below (and their far side).
    far = np.zeros(d.shape, bool)
    edge = np.zeros(d.shape, bool)
    for axis in (0, 1):
        a = np.take(d, range(0, d.shape[axis] - 1), axis=axis)
        b = np.take(d, range(1, d.shape[axis]), axis=axis)
        jump = (np.abs(a - b) > aug["edge_threshold"]) & (a > 0) & (b > 0)
        sl_a = [slice(None)] * 2
        sl_b = [slice(None)] * 2
        sl_a[axis] = slice(0, d.shape[axis] - 1)
        sl_b[axis] = slice(1, d.shape[axis])
        edge[tuple(sl_a)] |= jump
        edge[tuple(sl_b)] |= jump
        far[tuple(sl_a)] |= jump & (a > b)
        far[tuple(sl_b)] |= jump & (b > a)
    drop = edge & (rng.random(d.shape) < aug["edge_dropout"])
    radius = int(rng.integers(0, int(aug["shadow_radius"]) + 1))
    if radius > 0:
        # Shadows extend away from the near side along one random direction.
        dy, dx = [(0, 1), (0, -1), (1, 0), (-1, 0)][int(rng.integers(0, 4))]
        grown = far.copy()
        for step in range(1, radius + 1):
            grown |= np.roll(far, (dy * step, dx * step), axis=(0, 1))
        drop |= grown
    drop |= rng.random(d.shape) < aug["random_dropout"]
    d[drop] = 0.0
    return d


def network_input(view, stride, scale, clip):
    """C++ normalises the top-left (H//S*S) x (W//S*S) pixels of the view."""
    h = view.shape[0] // stride * stride
    w = view.shape[1] // stride * stride
    return normalise(view[:h, :w], scale, clip)


# ----------------------------------------------------------------------------
# data


class Unit:
    """One complete unit: its views (normalised), analytic tensor (channels
    first, uint8) and labels."""

    def __init__(self, dir_index, data_dir, name):
        self.dir_index = dir_index
        self.data_dir = data_dir
        self.name = name
        self.views = None      # float32 [V, H, W] raw metres
        self.analytic = None   # uint8 [V, C, H/S, W/S]
        self.labels = []


def read_datagen(data_dir):
    path = os.path.join(data_dir, "datagen.json")
    if not os.path.isfile(path):
        raise SystemExit("%s: missing (not a gads-datagen output?)" % path)
    with open(path) as f:
        meta = json.load(f)
    try:
        lay = meta["layout"]
        layout = {"num_angles": int(lay["num_angles"]), "num_depths": int(lay["num_depths"]),
                  "stride": int(lay["stride"])}
    except (KeyError, TypeError, ValueError) as e:
        raise SystemExit("%s: layout: %s" % (path, e))
    return meta, layout


def complete_units(data_dir):
    udir = os.path.join(data_dir, "units")
    if not os.path.isdir(udir):
        return []
    return sorted(f[:-len(".labels.csv")] for f in os.listdir(udir) if f.endswith(".labels.csv"))


def read_labels(path, layout, num_views, hs, ws):
    L, K = layout["num_angles"], layout["num_depths"]
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != LABEL_COLUMNS:
            raise SystemExit("%s: header %s, expected %s" % (path, reader.fieldnames,
                                                             ",".join(LABEL_COLUMNS)))
        for i, r in enumerate(reader):
            where = "%s:%d" % (path, i + 2)
            try:
                lab = {"unit": r["unit"], "condition": r["condition"], "scene": int(r["scene"]),
                       "view": int(r["view"]), "source": r["source"], "row": int(r["row"]),
                       "col": int(r["col"]), "angle_bin": int(r["angle_bin"]),
                       "depth_bin": int(r["depth_bin"]),
                       "analytic_quality": float(r["analytic_quality"]),
                       "outcome": r["outcome"], "blocked": int(r["blocked"]),
                       "target": r["target"] or ""}
            except (TypeError, ValueError) as e:
                raise SystemExit("%s: %s" % (where, e))
            if not (0 <= lab["view"] < num_views and 0 <= lab["row"] < hs and
                    0 <= lab["col"] < ws and 0 <= lab["angle_bin"] < L and
                    0 <= lab["depth_bin"] < K):
                raise SystemExit("%s: view/row/col/angle_bin/depth_bin out of range" % where)
            if lab["outcome"] not in OUTCOMES:
                raise SystemExit("%s: unknown outcome '%s'" % (where, lab["outcome"]))
            lab["success"] = 1 if lab["outcome"] == "success" else 0
            rows.append(lab)
    return rows


def load_unit(dir_index, data_dir, name, layout):
    """A complete unit (one scene of one condition). A unit whose scene gave
    no views has a header-only labels.csv and no .npy files: 0 views."""
    u = Unit(dir_index, data_dir, name)
    base = os.path.join(data_dir, "units", name)
    S, L, K = layout["stride"], layout["num_angles"], layout["num_depths"]
    if not os.path.isfile(base + ".views.npy"):
        u.views = np.zeros((0, S, S), dtype=np.float32)
        u.analytic = np.zeros((0, L * K, 1, 1), dtype=np.uint8)
        u.labels = read_labels(base + ".labels.csv", layout, 0, 1, 1)
        return u
    views = np.load(base + ".views.npy")
    ana = np.load(base + ".analytic.npy")
    if views.dtype != np.float32 or views.ndim != 3:
        raise SystemExit("%s.views.npy: %s %s, expected float32 [V,H,W]" % (base, views.dtype,
                                                                            views.shape))
    V, H, W = views.shape
    want = (V, H // S, W // S, L, K)
    if ana.dtype != np.uint8 or ana.shape != want:
        raise SystemExit("%s.analytic.npy: %s %s, expected uint8 %s (views %s, stride %d)"
                         % (base, ana.dtype, ana.shape, want, views.shape, S))
    u.views = views
    # [V, h, w, L, K] -> [V, L*K, h, w]: channel a*K + k, as the network's.
    u.analytic = np.ascontiguousarray(ana.reshape(V, H // S, W // S, L * K).transpose(0, 3, 1, 2))
    u.labels = read_labels(base + ".labels.csv", layout, V, H // S, W // S)
    for lab in u.labels:
        lab["key"] = (dir_index, name, lab["view"])
    return u


def unit_scene(u):
    """The unit's scene: its labels' (a unit is one scene), else the number
    ending its name (gads-datagen names units <condition>-<scene, 3 digits>),
    else None. Also whether its labels disagree."""
    scenes = sorted(set(l["scene"] for l in u.labels))
    if scenes:
        return scenes[0], len(scenes) > 1
    m = re.search(r"-(\d+)$", u.name)
    return (int(m.group(1)) if m else None), False


class Dataset:
    """All units, the split, normalised network inputs per view."""

    def __init__(self, cfg, unit_list, layout):
        self.cfg = cfg
        self.layout = layout
        self.units = []
        for d_i, d, name in unit_list:
            self.units.append(load_unit(d_i, d, name, layout))
        self.split()

    def split(self):
        sp = self.cfg["split"]
        held = set(sp["heldout_objects"] or [])
        self.view_info = {}   # key -> dict(unit, index, scene, split)
        self.labels = {"train": [], "val_scenes": [], "heldout_objects": [], "excluded": []}
        self.scene_conflicts = 0
        self.empty_units = 0
        for u in self.units:
            # A unit is one scene: all its views share its split. With
            # heldout_exclude_views, a scene in which any label aims at a
            # held-out object is kept out of training (its objects are the
            # same in every view).
            scene, conflict = unit_scene(u)
            self.scene_conflicts += int(conflict)
            self.empty_units += int(u.views.shape[0] == 0)
            if scene is None:
                split = "train" if sp["unknown_scene_views"] == "train" else "dropped"
            elif scene % sp["val_scene_modulo"] == sp["val_scene_remainder"]:
                split = "val"
            elif sp["heldout_exclude_views"] and any(l["target"] in held for l in u.labels):
                split = "heldout"
            else:
                split = "train"
            u.scene, u.split = scene, split
            for v in range(u.views.shape[0]):
                self.view_info[(u.dir_index, u.name, v)] = {"unit": u, "index": v,
                                                            "scene": scene, "split": split}
            for lab in u.labels:
                vsplit = self.view_info[lab["key"]]["split"]
                if lab["target"] in held:
                    self.labels["heldout_objects"].append(lab)
                elif vsplit == "val":
                    self.labels["val_scenes"].append(lab)
                elif vsplit == "train":
                    self.labels["train"].append(lab)
                else:
                    self.labels["excluded"].append(lab)
        self.inputs = {}

    def views_of(self, split):
        return [k for k, v in self.view_info.items() if v["split"] == split]

    def net_input(self, key):
        if key not in self.inputs:
            vi = self.view_info[key]
            inp = self.cfg["input"]
            self.inputs[key] = network_input(vi["unit"].views[vi["index"]], STRIDE,
                                             inp["scale"], inp["clip"])
        return self.inputs[key]

    def augmented_input(self, key, rng, aug):
        """The network input of an augmented copy of the view (augment_depth)."""
        vi = self.view_info[key]
        inp = self.cfg["input"]
        return network_input(augment_depth(vi["unit"].views[vi["index"]], rng, aug), STRIDE,
                             inp["scale"], inp["clip"])

    def analytic(self, key):
        vi = self.view_info[key]
        return vi["unit"].analytic[vi["index"]]


def summarise_labels(labels):
    n = len(labels)
    per = {o: 0 for o in OUTCOMES}
    src = {}
    cond = {}
    for l in labels:
        per[l["outcome"]] += 1
        s = src.setdefault(l["source"], [0, 0])
        s[0] += 1
        s[1] += l["success"]
        c = cond.setdefault(l["condition"], [0, 0])
        c[0] += 1
        c[1] += l["success"]
    succ = per["success"]
    return {"labels": n, "successes": succ, "success_rate": succ / n if n else None,
            "per_outcome": per, "blocked": sum(l["blocked"] for l in labels),
            "per_source": {k: {"labels": v[0], "success_rate": v[1] / v[0]}
                           for k, v in sorted(src.items())},
            "per_condition": {k: {"labels": v[0], "success_rate": v[1] / v[0]}
                              for k, v in sorted(cond.items())},
            "targets": len(set(l["target"] for l in labels))}


# ----------------------------------------------------------------------------
# network


def check_channels(channels):
    """model.channels: the output channels of the five hidden convolutions
    (stem 5x5/2, 3x3/2, 3x3, 3x3 dilation 2, 3x3 dilation 4); the last one is
    the head's feature count."""
    if (not isinstance(channels, list) or len(channels) != 5
            or not all(isinstance(c, int) and not isinstance(c, bool) and 1 <= c <= 256
                       for c in channels)):
        raise SystemExit("model.channels: %r (expected 5 integers in [1, 256], e.g. %r)"
                         % (channels, DEFAULT_CHANNELS))
    return channels


def build_net(num_channels, init_final_bias, channels=None):
    """The fully convolutional network (stride 4, logits of num_channels
    bins); `channels` = model.channels (default DEFAULT_CHANNELS)."""
    import torch.nn as nn
    c = check_channels(list(channels) if channels is not None else list(DEFAULT_CHANNELS))
    net = nn.Sequential(
        nn.Conv2d(1, c[0], 5, stride=2, padding=2), nn.ReLU(),
        nn.Conv2d(c[0], c[1], 3, stride=2, padding=1), nn.ReLU(),
        nn.Conv2d(c[1], c[2], 3, padding=1), nn.ReLU(),
        nn.Conv2d(c[2], c[3], 3, padding=2, dilation=2), nn.ReLU(),
        nn.Conv2d(c[3], c[4], 3, padding=4, dilation=4), nn.ReLU(),
        nn.Conv2d(c[4], num_channels, 1))  # logits; the exported net adds the Sigmoid
    import torch
    with torch.no_grad():
        net[-1].bias.fill_(float(init_final_bias))
    return net


def net_macs(num_channels, h=256, w=256, channels=None):
    c = list(channels) if channels is not None else list(DEFAULT_CHANNELS)
    h2, w2, h4, w4 = h // 2, w // 2, h // 4, w // 4
    return (h2 * w2 * c[0] * 25 + h4 * w4 * (c[1] * c[0] * 9 + c[2] * c[1] * 9 + c[3] * c[2] * 9
                                            + c[4] * c[3] * 9 + c[4] * num_channels))


# Quantile levels of the calibration table: finer towards the top, where the
# planner's best grasps and its min_quality threshold live.
CALIBRATION_LEVELS = np.unique(np.round(np.concatenate([
    np.linspace(0.0, 0.9, 19), np.linspace(0.9, 0.99, 19), np.linspace(0.99, 0.999, 10),
    [0.9995, 1.0]]), 6))


def calibration_table(network_values, analytic_values, levels=CALIBRATION_LEVELS):
    """The sidecar's calibration: a monotone piecewise-linear map that takes
    the network's quality distribution over the feasible bins to the analytic
    model's (quantile matching: the network's p-quantile goes to the analytic
    p-quantile), so the planner's thresholds (min_quality) keep their meaning
    and the within-view ranking is the network's. Returns (network, analytic)
    knots: network strictly increasing, analytic non-decreasing and > 0."""
    x = np.quantile(np.asarray(network_values, dtype=np.float64), levels)
    y = np.quantile(np.asarray(analytic_values, dtype=np.float64), levels)
    kx, ky = [], []
    for a, b in zip(x, y):  # ties of the network's quantiles: keep the last knot
        if kx and a <= kx[-1]:
            ky[-1] = max(ky[-1], b)
            continue
        kx.append(float(a))
        ky.append(float(b))
    if len(kx) < 2 or ky[0] <= 0:
        raise SystemExit("calibration: degenerate quantiles (network %s, analytic %s)"
                         % (kx[:3], ky[:3]))
    return [round(v, 6) for v in kx], [round(v, 6) for v in ky]


def apply_calibration(q, knots_x, knots_y):
    """What gads::LearnedCalibration::Apply does: linear between knots, the
    end values beyond them."""
    return np.interp(q, knots_x, knots_y)


def feasible_bin_values(ds, net, split="train"):
    """The network's (sigmoid) and the analytic model's qualities at every
    feasible bin (analytic > 0) of the split's views."""
    import torch
    nv, av = [], []
    for key in sorted(ds.views_of(split)):
        x = ds.net_input(key)
        with torch.no_grad():
            q = torch.sigmoid(net(torch.from_numpy(np.ascontiguousarray(
                x[None, None], dtype=np.float32)))).numpy()[0]
        a = ds.analytic(key).astype(np.float32) / 255.0  # (L*K, rows, cols)
        m = a > 0
        nv.append(q[:, :a.shape[1], :a.shape[2]][m])
        av.append(a[m])
    if not nv:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(nv), np.concatenate(av)


def receptive_field(net):
    """Width [px] of the input window one output cell reads (the sidecar's
    network.receptive_field: the C++ model runs the network on the feasible
    cells' box widened by half of it). Every conv must pad 'same' (window
    centred on the cell), which the C++ side relies on."""
    import torch
    rf, jump = 1, 1
    for m in net:
        if not isinstance(m, torch.nn.Conv2d):
            continue
        k, d, s, p = m.kernel_size[0], m.dilation[0], m.stride[0], m.padding[0]
        if m.kernel_size[0] != m.kernel_size[1] or p != d * (k - 1) // 2:
            raise SystemExit("receptive_field: conv %s does not pad 'same'" % (m,))
        rf += (k - 1) * d * jump
        jump *= s
    return rf


def architecture(channels):
    """The sidecar's network.architecture line for model.channels."""
    c = list(channels)
    return ("conv5x5 s2 p2 (1->%d) ReLU; conv3x3 s2 p1 (%d->%d) ReLU; conv3x3 p1 (%d->%d) "
            "ReLU; conv3x3 dil2 p2 (%d->%d) ReLU; conv3x3 dil4 p4 (%d->%d) ReLU; "
            "conv1x1 (%d->L*K); Sigmoid" % (c[0], c[0], c[1], c[1], c[2], c[2], c[3], c[3],
                                            c[4], c[4]))


def analytic_logit(xp, q):
    """logit of an analytic quality, clamped to [1e-4, 1 - 1e-4] (as C++);
    xp: torch (tensors) or numpy (arrays)."""
    q = q.clip(1e-4, 1.0 - 1e-4)
    return xp.log(q) - xp.log1p(-q)


# ----------------------------------------------------------------------------
# training


def random_crop(rng, h, w, crop):
    """Offsets (multiples of STRIDE) of a crop x crop window; crop 0 = whole view."""
    if crop <= 0 or (crop >= h and crop >= w):
        return 0, 0, h, w
    ch, cw = min(crop, h), min(crop, w)
    y0 = STRIDE * int(rng.integers(0, (h - ch) // STRIDE + 1))
    x0 = STRIDE * int(rng.integers(0, (w - cw) // STRIDE + 1))
    return y0, x0, ch, cw


def label_offset(labels, iterations=50):
    """The b that maximises the likelihood of the labels' outcomes under
    sigmoid(logit(analytic_quality) + b) (Newton's method; 0 without labels)."""
    if not labels:
        return 0.0
    q = np.clip(np.array([l["analytic_quality"] for l in labels], dtype=np.float64), 1e-4,
                1 - 1e-4)
    y = np.array([l["success"] for l in labels], dtype=np.float64)
    t = np.log(q) - np.log1p(-q)
    b = 0.0
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-(t + b)))
        step = np.sum(y - p) / max(np.sum(p * (1 - p)), 1e-12)
        b += step
        if abs(step) < 1e-10:
            break
    return float(b)


def residual_terms(torch, logits, ana_u8):
    """(sum of squared residual logits over the feasible bins, their count): the
    pull of a residual model towards the analytic model (finetune.residual_l2)."""
    m = (ana_u8 > 0).float()
    return (logits * logits * m).sum(), m.sum()


def distill_terms(torch, F, logits, ana_u8, zero_weight):
    """(weighted BCE sum, weight sum) of logits vs analytic/255."""
    target = ana_u8.float() / 255.0
    weight = torch.where(ana_u8 > 0, torch.ones_like(target), torch.full_like(target, zero_weight))
    bce = F.binary_cross_entropy_with_logits(logits, target, reduction="none")
    return (bce * weight).sum(), weight.sum()


def make_items(ds, keys, rng, crop, crops_per_view, labels_by_view=None, aug=None):
    """One training item per (view, crop): input, analytic target, labels in the crop.
    `aug` (the augment section, or None): with its probability a view's input is an
    augmented copy (augment_depth) for all its crops of this epoch."""
    items = []
    for key in keys:
        if aug is not None and aug["probability"] > 0 and rng.random() < aug["probability"]:
            x = ds.augmented_input(key, rng, aug)
        else:
            x = ds.net_input(key)
        a = ds.analytic(key)
        for _ in range(max(1, crops_per_view)):
            y0, x0, ch, cw = random_crop(rng, x.shape[0], x.shape[1], crop)
            r0, c0 = y0 // STRIDE, x0 // STRIDE
            item = {"x": x[y0:y0 + ch, x0:x0 + cw],
                    "a": a[:, r0:r0 + ch // STRIDE, c0:c0 + cw // STRIDE], "labels": []}
            if labels_by_view is not None:
                for (r, c, chan, y, w, qa) in labels_by_view.get(key, []):
                    rr, cc = r - r0, c - c0
                    if 0 <= rr < ch // STRIDE and 0 <= cc < cw // STRIDE:
                        item["labels"].append((rr, cc, chan, y, w, qa))
            items.append(item)
    return items


def lr_at(epoch, epochs, lr, lr_final):
    """Cosine from lr to lr_final over the epochs (per epoch, so resumes agree)."""
    if epochs <= 1:
        return lr
    t = epoch / (epochs - 1)
    return lr_final + 0.5 * (lr - lr_final) * (1 + math.cos(math.pi * t))


def train_stage(stage, ds, cfg, outdir, runlog, init_state):
    import torch
    import torch.nn.functional as F
    sc = cfg[stage]
    C = ds.layout["num_angles"] * ds.layout["num_depths"]
    final_path = os.path.join(outdir, stage + ".pt")
    ckpt_dir = os.path.join(outdir, "checkpoints")
    os.makedirs(ckpt_dir, exist_ok=True)
    ckpt_path = os.path.join(ckpt_dir, stage + ".pt")
    chash = config_hash({"stage": stage, "cfg": sc, "seed": cfg["seed"], "input": cfg["input"],
                         "split": cfg["split"], "model": cfg["model"],
                         "augment": cfg["augment"] if sc.get("augment") else None})

    seed = int(cfg["seed"]) + (1000 if stage == "finetune" else 0)
    torch.manual_seed(seed)
    rng = np.random.Generator(np.random.PCG64(seed))
    net = build_net(C, cfg["model"]["init_final_bias"], cfg["model"]["channels"])
    if init_state is not None:
        net.load_state_dict(init_state)
    combine = sc.get("combine", "replace") if stage == "finetune" else "replace"
    if combine == "residual":
        # A correction of the analytic model starts at none: zero head (a
        # resumed run then loads its checkpoint over it).
        with torch.no_grad():
            net[-1].weight.zero_()
            net[-1].bias.zero_()
    convs = [m for m in net if isinstance(m, torch.nn.Conv2d)]
    for m in convs[:int(sc.get("freeze_layers", 0))]:  # keep the first convs as distilled
        for prm in m.parameters():
            prm.requires_grad_(False)
    params = [prm for prm in net.parameters() if prm.requires_grad]
    # residual: one free constant added to every labelled logit, outside the
    # residual_l2 pull, takes up the gap between the analytic scale and the
    # labels' success rate, so that the network's output is only a
    # correction of the ranking (the export drops the constant).
    offset = None
    if combine == "residual":
        # Starts at the constant's maximum-likelihood value over the training
        # labels (z = 0), so that z is not pushed to carry it first.
        offset = torch.tensor([label_offset(ds.labels["train"])], requires_grad=True)
        params.append(offset)
    opt = torch.optim.Adam(params, lr=sc["lr"], weight_decay=sc["weight_decay"])
    start_epoch = 0
    history = []
    ck = {}
    if os.path.isfile(ckpt_path):
        ck = torch.load(ckpt_path)
        if ck.get("config_hash") != chash:
            raise SystemExit("%s: checkpoint of a different config (delete it, or the OUTDIR, "
                             "to start %s again)" % (ckpt_path, stage))
        net.load_state_dict(ck["model"])
        if offset is not None:
            with torch.no_grad():
                offset.fill_(float(ck.get("offset", 0.0)))
        opt.load_state_dict(ck["optimiser"])
        rng.bit_generator.state = ck["numpy_rng"]
        torch.set_rng_state(ck["torch_rng"])
        start_epoch = ck["epoch"]
        history = ck["history"]
        log("[%s] resuming after epoch %d/%d from %s" % (stage, start_epoch, sc["epochs"],
                                                         ckpt_path))
        runlog(stage=stage, event="resume", epoch=start_epoch)

    train_keys = sorted(ds.views_of("train"))
    if not train_keys:
        raise SystemExit("[%s] no training views" % stage)
    labels_by_view = None
    pos_weight = 1.0
    if stage == "finetune":
        tl = ds.labels["train"]
        n_pos = sum(l["success"] for l in tl)
        n_neg = len(tl) - n_pos
        if sc["class_balance"] == "balanced" and n_pos > 0 and n_neg > 0:
            m = float(sc["max_pos_weight"])
            pos_weight = min(max(n_neg / n_pos, 1.0 / m), m)
        elif sc["class_balance"] not in ("none", "balanced"):
            raise SystemExit("finetune.class_balance: '%s' (expected none or balanced)"
                             % sc["class_balance"])
        K = ds.layout["num_depths"]
        labels_by_view = {}
        for l in tl:
            labels_by_view.setdefault(l["key"], []).append(
                (l["row"], l["col"], l["angle_bin"] * K + l["depth_bin"], float(l["success"]),
                 pos_weight if l["success"] else 1.0, float(l["analytic_quality"])))
        log("[finetune] %d training labels (%d successes), positive weight %.3f"
            % (len(tl), n_pos, pos_weight))

    select = sc.get("select", "last")  # checked by load_config
    if select == "best_val_auc" and not ds.labels["val_scenes"]:
        raise SystemExit("%s.select: best_val_auc needs labels on validation scenes (none)"
                         % stage)
    best = ck.get("best") if start_epoch > 0 else None
    crops_per_view = sc.get("crops_per_view", 1)
    t_stage = time.time()
    for epoch in range(start_epoch, sc["epochs"]):
        t0 = time.time()
        lr = lr_at(epoch, sc["epochs"], sc["lr"], sc["lr_final"])
        for g in opt.param_groups:
            g["lr"] = lr
        order = [train_keys[i] for i in rng.permutation(len(train_keys))]
        items = make_items(ds, order, rng, sc["crop"], crops_per_view, labels_by_view,
                           cfg["augment"] if sc.get("augment") else None)
        items = [items[i] for i in rng.permutation(len(items))]
        sums = {"loss": 0.0, "distill": 0.0, "label": 0.0, "batches": 0, "labels": 0}
        bs = int(sc["batch_size"])
        net.train()
        for b in range(0, len(items), bs):
            batch = items[b:b + bs]
            groups = {}
            for it in batch:
                groups.setdefault(it["x"].shape, []).append(it)
            d_sum = torch.zeros(())
            d_w = torch.zeros(())
            l_sum = torch.zeros(())
            l_w = 0.0
            for shape, its in groups.items():
                x = torch.from_numpy(np.stack([it["x"] for it in its])[:, None])
                a = torch.from_numpy(np.stack([it["a"] for it in its]))
                logits = net(x)
                if combine == "residual":
                    s, w = residual_terms(torch, logits, a)
                else:
                    s, w = distill_terms(torch, F, logits, a, sc["zero_weight"])
                d_sum = d_sum + s
                d_w = d_w + w
                if labels_by_view is not None:
                    idx = [(i, ch, r, c, y, wt, qa) for i, it in enumerate(its)
                           for (r, c, ch, y, wt, qa) in it["labels"]]
                    if idx:
                        t = torch.tensor(idx, dtype=torch.float64)
                        ii = t[:, 0].long()
                        chh = t[:, 1].long()
                        rr = t[:, 2].long()
                        cc = t[:, 3].long()
                        pred = logits[ii, chh, rr, cc]
                        if combine == "residual":
                            pred = analytic_logit(torch, t[:, 6].float()) + pred + offset
                        y = t[:, 4].float()
                        wt = t[:, 5].float()
                        l_sum = l_sum + (F.binary_cross_entropy_with_logits(
                            pred, y, reduction="none") * wt).sum()
                        l_w += float(wt.sum())
                        sums["labels"] += len(idx)
            distill = d_sum / d_w.clamp(min=1e-6)
            if labels_by_view is None:
                loss = distill
                label_loss = torch.zeros(())
            else:
                label_loss = l_sum / max(l_w, 1e-6)
                loss = label_loss + (sc["residual_l2"] if combine == "residual"
                                     else sc["distill_weight"]) * distill
            opt.zero_grad()
            loss.backward()
            if sc.get("grad_clip", 0) > 0:
                torch.nn.utils.clip_grad_norm_(net.parameters(), sc["grad_clip"])
            opt.step()
            sums["loss"] += float(loss)
            sums["distill"] += float(distill)
            sums["label"] += float(label_loss)
            sums["batches"] += 1
        nb = max(sums["batches"], 1)
        dt = time.time() - t0
        rec = {"epoch": epoch + 1, "epochs": sc["epochs"], "lr": lr, "loss": sums["loss"] / nb,
               "distill": sums["distill"] / nb, "seconds": dt, "items": len(items)}
        if offset is not None:
            rec["offset"] = float(offset)
        if labels_by_view is not None:
            rec["label"] = sums["label"] / nb
            rec["labels_seen"] = sums["labels"]
        if select == "best_val_auc":
            rec["val_auc"] = val_scenes_auc(net, ds, torch, combine)
            if best is None or (rec["val_auc"] or 0.0) > best["val_auc"]:
                best = {"epoch": epoch + 1, "val_auc": rec["val_auc"] or 0.0,
                        "model": copy.deepcopy(net.state_dict())}
        history.append(rec)
        log("[%s] epoch %d/%d lr %.2e loss %.4f distill %.4f%s%s  %.1fs (%d items)"
            % (stage, epoch + 1, sc["epochs"], lr, rec["loss"], rec["distill"],
               (" label %.4f" % rec["label"]) if "label" in rec else "",
               (" val AUC %s" % fmt(rec["val_auc"])) if "val_auc" in rec else "", dt,
               len(items)))
        runlog(stage=stage, event="epoch", **rec)
        tmp = ckpt_path + ".tmp"
        torch.save({"epoch": epoch + 1, "model": net.state_dict(), "optimiser": opt.state_dict(),
                    "numpy_rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(),
                    "history": history, "config_hash": chash, "best": best,
                    "offset": float(offset) if offset is not None else None}, tmp)
        os.replace(tmp, ckpt_path)
    weights = net.state_dict()
    if select == "best_val_auc" and best is not None:
        weights = best["model"]
        log("[%s] selected epoch %d of %d (validation-scene AUC %.3f)"
            % (stage, best["epoch"], sc["epochs"], best["val_auc"]))
    final = {"model": weights, "history": history, "config": sc,
             "selected_epoch": best["epoch"] if select == "best_val_auc" and best else None,
             "config_hash": chash, "pos_weight": pos_weight, "layout": ds.layout,
             "train_views": len(train_keys), "finished": now_utc(),
             "seconds_this_run": time.time() - t_stage}
    tmp = final_path + ".tmp"
    torch.save(final, tmp)
    os.replace(tmp, final_path)
    return final


# ----------------------------------------------------------------------------
# validation metrics


def roc_auc(scores, labels):
    """ROC-AUC by the rank-sum (Mann-Whitney U) with average ranks for ties;
    None unless both classes are present."""
    s = np.asarray(scores, dtype=np.float64)
    y = np.asarray(labels).astype(bool)
    n_pos = int(y.sum())
    n_neg = len(y) - n_pos
    if n_pos == 0 or n_neg == 0:
        return None
    order = np.argsort(s, kind="mergesort")
    _, first, counts = np.unique(s[order], return_index=True, return_counts=True)
    ranks = np.empty(len(s), dtype=np.float64)
    # every member of a tie group gets the group's average 1-based rank
    ranks[order] = np.repeat(first + (counts - 1) / 2.0 + 1.0, counts)
    return float((ranks[y].sum() - n_pos * (n_pos + 1) / 2.0) / (n_pos * n_neg))


def precision_at(scores, labels, fraction):
    """Fraction of successes among the top `fraction` by score (k = ceil(f*n));
    rows tied with the k-th score count by the expected value under a random
    tie-break, so the figure does not depend on row order."""
    s = np.asarray(scores, dtype=np.float64)
    y = np.asarray(labels, dtype=np.float64)
    n = len(s)
    if n == 0:
        return None
    k = max(1, int(math.ceil(fraction * n - 1e-9)))
    thr = np.sort(s)[::-1][k - 1]
    above = s > thr
    tied = s == thr
    need = k - int(above.sum())
    total = y[above].sum() + (y[tied].sum() * need / tied.sum())
    return float(total / k)


def score_metrics(s, y, top_fractions):
    """ROC-AUC and the precision of each top fraction of scores s on labels y."""
    m = {"roc_auc": roc_auc(s, y)}
    for f in top_fractions:
        m["precision_top_%d%%" % round(100 * f)] = precision_at(s, y, f)
    return m


def metric_block(scores_by_name, y, cfg_v, rng):
    out = {"rows": int(len(y)), "successes": int(np.sum(y)),
           "success_rate": float(np.mean(y)) if len(y) else None}
    for name, s in scores_by_name.items():
        m = score_metrics(s, y, cfg_v["top_fractions"])
        nb = int(cfg_v["bootstrap"])
        if nb > 0 and m["roc_auc"] is not None:
            vals = []
            for _ in range(nb):
                idx = rng.integers(0, len(y), len(y))
                a = roc_auc(s[idx], y[idx])
                if a is not None:
                    vals.append(a)
            if vals:
                m["roc_auc_ci95"] = [float(np.percentile(vals, 2.5)),
                                     float(np.percentile(vals, 97.5))]
        out[name] = m
    return out


def logits_at_labels(net, ds, labels, torch):
    """The network's logit z at each label's cell/channel (whole views)."""
    K = ds.layout["num_depths"]
    by_view = {}
    for i, l in enumerate(labels):
        by_view.setdefault(l["key"], []).append(i)
    out = np.zeros(len(labels), dtype=np.float64)
    net.eval()
    with torch.no_grad():
        for key, idxs in by_view.items():
            z = net(torch.from_numpy(ds.net_input(key)[None, None]))[0].numpy()
            for i in idxs:
                l = labels[i]
                out[i] = z[l["angle_bin"] * K + l["depth_bin"], l["row"], l["col"]]
    return out


def predict_at_labels(net, ds, labels, torch, combine="replace"):
    """The model's quality at each label's cell/channel: sigmoid(z), or with
    combine residual sigmoid(logit(the label's analytic quality) + z) (a
    learned correction of the analytic model, which C++ evaluates anyway for
    feasibility)."""
    z = logits_at_labels(net, ds, labels, torch)
    if combine == "residual":
        qa = np.array([l["analytic_quality"] for l in labels], dtype=np.float64)
        z = analytic_logit(np, qa) + z
    return 1.0 / (1.0 + np.exp(-z))


def val_scenes_auc(net, ds, torch, combine="replace"):
    """ROC-AUC of the model's quality at the validation scenes' labels
    (finetune.select: best_val_auc); the network is left in eval mode."""
    labels = ds.labels["val_scenes"]
    y = np.array([l["success"] for l in labels], dtype=np.int64)
    return roc_auc(predict_at_labels(net, ds, labels, torch, combine), y)


def distill_fidelity(net, ds, keys, torch, max_views=50):
    """Mean |net - analytic| over feasible cells (analytic > 0) and over
    infeasible ones, on up to max_views views."""
    if not keys:
        return None
    e_pos = n_pos = e_zero = n_zero = 0.0
    net.eval()
    with torch.no_grad():
        for key in keys[:max_views]:
            q = torch.sigmoid(net(torch.from_numpy(ds.net_input(key)[None, None])))[0].numpy()
            a = ds.analytic(key).astype(np.float32) / 255.0
            m = a > 0
            e_pos += float(np.abs(q - a)[m].sum())
            n_pos += float(m.sum())
            e_zero += float(q[~m].sum())
            n_zero += float((~m).sum())
    return {"views": min(len(keys), max_views),
            "mae_feasible": e_pos / n_pos if n_pos else None,
            "mean_output_infeasible": e_zero / n_zero if n_zero else None}


def validate_stage(ds, cfg, outdir, runlog):
    import torch
    cv = cfg["validate"]
    C = ds.layout["num_angles"] * ds.layout["num_depths"]
    nets = {}
    for name, f in (("learned", "finetune.pt"), ("pretrained", "pretrain.pt")):
        st = torch.load(os.path.join(outdir, f))
        net = build_net(C, 0.0, cfg["model"]["channels"])
        net.load_state_dict(st["model"])
        nets[name] = net
    rng = np.random.Generator(np.random.PCG64(int(cfg["seed"]) + 2000))
    result = {"created": now_utc(), "scores": {
        "learned": "fine-tuned network output at the labelled cell/channel",
        "pretrained": "distilled-only network (pretrain stage) output",
        "analytic": "analytic_quality column"}, "sets": {}}
    for set_name in ("val_scenes", "heldout_objects", "train"):
        labels = ds.labels[set_name]
        if not labels:
            result["sets"][set_name] = {"rows": 0}
            continue
        y = np.array([l["success"] for l in labels], dtype=np.int64)
        scores = {n: predict_at_labels(net, ds, labels, torch,
                                       cfg["finetune"]["combine"] if n == "learned" else "replace")
                  for n, net in nets.items()}
        scores["analytic"] = np.array([l["analytic_quality"] for l in labels])
        block = {"all": metric_block(scores, y, cv, rng)}
        for src in ("best", "random"):
            m = np.array([l["source"] == src for l in labels])
            n_s = int(m.sum())
            n_p = int(y[m].sum())
            if n_s >= cv["min_rows"] and min(n_p, n_s - n_p) >= cv["min_per_class"]:
                block["source_" + src] = metric_block({k: v[m] for k, v in scores.items()},
                                                      y[m], cv, rng)
            else:
                block["source_" + src] = {"rows": n_s, "successes": n_p,
                                          "skipped": "fewer than min_rows rows or "
                                                     "min_per_class of a class"}
        result["sets"][set_name] = block
        a = block["all"]
        log("[validate] %-15s %5d rows, success %.3f | AUC learned %s pretrained %s "
            "analytic %s" % (set_name, a["rows"], a["success_rate"],
                             fmt(a["learned"]["roc_auc"]), fmt(a["pretrained"]["roc_auc"]),
                             fmt(a["analytic"]["roc_auc"])))
    result["distillation"] = {
        split: distill_fidelity(nets["learned"], ds, sorted(ds.views_of(split)), torch)
        for split in ("val", "train")}
    result["distillation_pretrained"] = {
        split: distill_fidelity(nets["pretrained"], ds, sorted(ds.views_of(split)), torch)
        for split in ("val", "train")}
    write_json(os.path.join(outdir, "validation.json"), result)
    runlog(stage="validate", event="done", summary={
        k: (v.get("all", {}).get("learned", {}).get("roc_auc") if "all" in v else None)
        for k, v in result["sets"].items()})
    return result


def fmt(v):
    return "n/a" if v is None else "%.3f" % v


# ----------------------------------------------------------------------------
# export


def replay_onnx(model, x):
    """Runs the exported graph from the file's own nodes, attributes and
    initialisers (Conv/Relu/Sigmoid only), as an independent check of the
    export (no onnxruntime here)."""
    import torch
    import torch.nn.functional as F
    from onnx import numpy_helper
    init = {t.name: torch.from_numpy(numpy_helper.to_array(t).copy())
            for t in model.graph.initializer}
    vals = {model.graph.input[0].name: torch.from_numpy(x)}
    for node in model.graph.node:
        att = {a.name: a for a in node.attribute}
        ins = [vals[n] if n in vals else init[n] for n in node.input]
        if node.op_type == "Conv":
            pads = list(att["pads"].ints) if "pads" in att else [0, 0, 0, 0]
            if pads[0] != pads[2] or pads[1] != pads[3]:
                raise RuntimeError("asymmetric pads")
            y = F.conv2d(ins[0], ins[1], ins[2] if len(ins) > 2 else None,
                         stride=tuple(att["strides"].ints) if "strides" in att else 1,
                         padding=(pads[0], pads[1]),
                         dilation=tuple(att["dilations"].ints) if "dilations" in att else 1,
                         groups=att["group"].i if "group" in att else 1)
        elif node.op_type == "Relu":
            y = torch.relu(ins[0])
        elif node.op_type == "Sigmoid":
            y = torch.sigmoid(ins[0])
        else:
            raise RuntimeError("op %s" % node.op_type)
        vals[node.output[0]] = y
    return vals[model.graph.output[0].name].numpy()


def mean_blend_validation(net, ds, cfg, calibration):
    """ROC-AUC and top-k precision of export.combine mean's quality, (1 - w)
    analytic + w calibration(network), at the validation scenes' and the
    held-out objects' labels."""
    import torch
    w = float(cfg["export"]["mean_weight"])
    out = {"rule": "(1 - w) analytic + w calibrated network", "weight": w}
    for set_name in ("val_scenes", "heldout_objects"):
        labels = ds.labels[set_name]
        if not labels:
            out[set_name] = {"rows": 0}
            continue
        y = np.array([l["success"] for l in labels], dtype=np.int64)
        qn = predict_at_labels(net, ds, labels, torch)
        if calibration:
            qn = apply_calibration(qn, calibration["network"], calibration["analytic"])
        qa = np.array([l["analytic_quality"] for l in labels])
        q = (1 - w) * qa + w * qn
        out[set_name] = {"rows": int(len(y)),
                         **score_metrics(q, y, cfg["validate"]["top_fractions"])}
    return out


def fold_residual_offset(net, ds, torch):
    """Subtracts the median residual logit at the training labels from the
    head's bias and returns it: the success rate of the labelled grasps is far
    above the analytic qualities, and without this the residual model would
    lift every quality by that offset (min_quality and the direction scores
    are set on the analytic scale). A constant does not change any ranking."""
    labels = ds.labels["train"]
    if not labels:
        return 0.0
    offset = float(np.median(logits_at_labels(net, ds, labels, torch)))
    with torch.no_grad():
        net[-1].bias -= offset
    return offset


def export_stage(ds, cfg, outdir, stats, validation, runlog, stem):
    import torch
    import onnx
    ce = cfg["export"]
    L, K = ds.layout["num_angles"], ds.layout["num_depths"]
    C = L * K
    if ce["model"] not in ("finetune", "pretrain"):
        raise SystemExit("export.model: '%s' (expected finetune or pretrain)" % ce["model"])
    st = torch.load(os.path.join(outdir, ce["model"] + ".pt"))
    net = build_net(C, 0.0, cfg["model"]["channels"])
    net.load_state_dict(st["model"])
    net.eval()
    combine = cfg["finetune"]["combine"] if ce["model"] == "finetune" else "replace"
    if combine == "replace":
        combine = ce["combine"]
    residual_offset = None
    if combine == "residual":
        residual_offset = fold_residual_offset(net, ds, torch)
        log("[export] residual model: median correction %.3f (logit) at the training labels "
            "folded out of the head's bias" % residual_offset)
    full = torch.nn.Sequential(*list(net.children()), torch.nn.Sigmoid())
    full.eval()

    # Reference input: a seeded, 4-aligned crop of a real (normalised) view,
    # a validation view when there is one.
    rng = np.random.Generator(np.random.PCG64(int(cfg["seed"]) + 3000))
    n = int(ce["reference_size"])
    if n % STRIDE:
        raise SystemExit("export.reference_size must be a multiple of %d" % STRIDE)
    source = "random"
    keys = sorted(ds.views_of("val")) or sorted(ds.views_of("train"))
    keys = [k for k in keys if min(ds.net_input(k).shape) >= n]
    if keys:
        # of 16 seeded candidate crops, the one with the most structure (std)
        best = None
        for _ in range(16):
            key = keys[int(rng.integers(0, len(keys)))]
            x = ds.net_input(key)
            y0, x0, _, _ = random_crop(rng, x.shape[0], x.shape[1], n)
            sd = float(np.std(x[y0:y0 + n, x0:x0 + n]))
            if best is None or sd > best[0]:
                best = (sd, key, y0, x0)
        _, key, y0, x0 = best
        x = ds.net_input(key)
        ref_in = np.ascontiguousarray(x[y0:y0 + n, x0:x0 + n][None, None], dtype=np.float32)
        source = "%s view %d crop at (row %d, col %d) px" % (key[1], key[2], y0, x0)
    else:
        clip = float(cfg["input"]["clip"])
        ref_in = np.clip(rng.normal(0, 1.5, (1, 1, n, n)), -clip, clip).astype(np.float32)
    with torch.no_grad():
        ref_out = full(torch.from_numpy(ref_in)).numpy().astype(np.float32)

    onnx_path = stem + ".onnx"
    tmp = onnx_path + ".tmp"
    with torch.no_grad():
        torch.onnx.export(full, torch.from_numpy(ref_in), tmp, opset_version=int(ce["opset"]),
                          input_names=["depth"], output_names=["quality"],
                          dynamic_axes={"depth": {2: "height", 3: "width"},
                                        "quality": {2: "rows", 3: "cols"}},
                          do_constant_folding=True, export_params=True)
    model = onnx.load(tmp)
    onnx.checker.check_model(model)
    ops = sorted(set(nd.op_type for nd in model.graph.node))
    if not set(ops) <= {"Conv", "Relu", "Sigmoid"}:
        raise SystemExit("export: unexpected ONNX ops %s (contract: Conv, Relu, Sigmoid)" % ops)
    if [i.name for i in model.graph.input] != ["depth"] or \
            [o.name for o in model.graph.output] != ["quality"]:
        raise SystemExit("export: inputs/outputs not depth/quality")
    opset = [o.version for o in model.opset_import if o.domain in ("", "ai.onnx")]
    replay = replay_onnx(model, ref_in)
    replay_err = float(np.max(np.abs(replay - ref_out)))
    if replay_err > 1e-5:
        raise SystemExit("export: ONNX replay differs from torch by %g" % replay_err)
    # Another size (dynamic axes) through the replay.
    x2 = np.ascontiguousarray(np.tile(ref_in, (1, 1, 2, 1))[:, :, :, : n - STRIDE])
    with torch.no_grad():
        o2 = full(torch.from_numpy(x2)).numpy()
    r2 = replay_onnx(model, x2)
    if o2.shape != (1, C, 2 * n // STRIDE, (n - STRIDE) // STRIDE) or \
            float(np.max(np.abs(r2 - o2))) > 1e-5:
        raise SystemExit("export: dynamic-size check failed")
    os.replace(tmp, onnx_path)

    calibration = None
    if ce.get("calibrate", True) and combine == "residual":
        log("[export] no calibration: a residual model's qualities are on the analytic scale")
    elif ce.get("calibrate", True):
        nv, av = feasible_bin_values(ds, net)
        if nv.size >= 2:
            kx, ky = calibration_table(nv, av)
            calibration = {
                "rule": "quantile map of the network's qualities onto the analytic model's, "
                        "over the feasible bins of the training views; linear between knots",
                "bins": int(nv.size), "network": kx, "analytic": ky}
            log("[export] calibration: %d knots from %d feasible bins; network 0.99-quantile "
                "%.3f -> %.3f" % (len(kx), nv.size, np.quantile(nv, 0.99),
                                  apply_calibration(np.quantile(nv, 0.99), kx, ky)))

    mean_validation = None
    if combine == "mean":
        mean_validation = mean_blend_validation(net, ds, cfg, calibration)
        log("[export] mean of analytic and network (weight %.2f): validation-scene AUC %s, "
            "held-out objects %s" % (ce["mean_weight"],
                                     fmt(mean_validation["val_scenes"].get("roc_auc")),
                                     fmt(mean_validation["heldout_objects"].get("roc_auc"))))

    base = os.path.basename(stem)
    np.save(stem + ".reference_input.npy", ref_in)
    np.save(stem + ".reference_output.npy", ref_out)

    def vsum(block):
        if not block or "all" not in block:
            return {"rows": block.get("rows", 0) if block else 0}
        a = block["all"]
        out = {"rows": a["rows"], "success_rate": a["success_rate"]}
        for name in ("learned", "pretrained", "analytic"):
            out[name] = a[name]
        for src in ("source_best", "source_random"):
            if "learned" in block.get(src, {}):
                out[src] = {k: block[src][k] for k in ("rows", "success_rate", "learned",
                                                       "analytic")}
        return out

    sidecar = {
        "format": FORMAT,
        "layout": {"num_angles": L, "num_depths": K, "stride": ds.layout["stride"]},
        "input": {"scale": float(cfg["input"]["scale"]), "clip": float(cfg["input"]["clip"])},
        "network": {"file": base + ".onnx", "weights": ce["model"], "input": "depth",
                    "output": "quality",
                    "opset": opset[0] if opset else None, "ops": ops,
                    "combine": combine, "residual_offset": residual_offset,
                    "mean_weight": float(ce["mean_weight"]) if combine == "mean" else None,
                    "architecture": architecture(cfg["model"]["channels"]), "channels": C,
                    "channel_index": "a*K + k",
                    "macs_per_256x256": net_macs(C, channels=cfg["model"]["channels"]),
                    "receptive_field": receptive_field(net),
                    "parameters": int(sum(p.numel() for p in net.parameters()))},
        "training": cfg,
        "data": dict({k: stats[k] for k in ("created", "data_dirs", "datagen", "units",
                                            "views", "labels", "views_per_split",
                                            "units_per_split", "splits", "split_rule",
                                            "checks") if k in stats},
                     units_per_dir={d: sum(1 for e in stats["units_used"] if e["dir"] == d)
                                    for d in stats["data_dirs"]}),
        "validation": dict({k: vsum(v) for k, v in validation["sets"].items()},
                           **({"mean": mean_validation} if mean_validation else {})),
        "calibration": calibration,
        "reference": {"input": base + ".reference_input.npy",
                      "output": base + ".reference_output.npy",
                      "input_shape": list(ref_in.shape), "output_shape": list(ref_out.shape),
                      "input_source": source, "normalised": True},
        "created": now_utc(),
    }
    sidecar["validation"]["distillation_val"] = validation.get("distillation", {}).get("val")
    text = ("# GADS learned grasp-quality model sidecar (sim/learn/train.py)\n" +
            to_yaml(sidecar))
    try:
        import yaml
        back = yaml.safe_load(text)
        assert back["format"] == FORMAT and back["layout"] == sidecar["layout"] and \
            back["input"] == sidecar["input"] and back["reference"]["input"] == \
            sidecar["reference"]["input"]
    except ImportError:
        pass
    write_atomic(stem + ".yaml", text)
    log("[export] %s (ops %s, opset %s, replay max err %.2e), %s, reference %s -> %s"
        % (onnx_path, ",".join(ops), opset, replay_err, stem + ".yaml",
           list(ref_in.shape), list(ref_out.shape)))
    runlog(stage="export", event="done", onnx=onnx_path, replay_err=replay_err, ops=ops)


# ----------------------------------------------------------------------------
# stats


def stats_stage(data_dirs, cfg, outdir, runlog):
    layouts = []
    metas = []
    unit_list = []
    for i, d in enumerate(data_dirs):
        meta, layout = read_datagen(d)
        metas.append(meta)
        layouts.append(layout)
        for u in complete_units(d):
            unit_list.append((i, d, u))
    for d, lay in zip(data_dirs, layouts):
        if lay != layouts[0]:
            raise SystemExit("%s: layout %s differs from %s's %s" % (d, lay, data_dirs[0],
                                                                    layouts[0]))
    layout = layouts[0]
    if layout["stride"] != STRIDE:
        raise SystemExit("layout.stride = %d: the network's stride is %d" % (layout["stride"],
                                                                          STRIDE))
    if not unit_list:
        raise SystemExit("no complete units (units/*.labels.csv) in %s" % data_dirs)
    ds = Dataset(cfg, unit_list, layout)
    views_by_split = {}
    for v in ds.view_info.values():
        views_by_split[v["split"]] = views_by_split.get(v["split"], 0) + 1
    # Sanity: analytic.npy at the label cell vs the analytic_quality column.
    diffs = []
    zero_cells = 0
    K = layout["num_depths"]
    for u in ds.units:
        for l in u.labels:
            a = u.analytic[l["view"], l["angle_bin"] * K + l["depth_bin"], l["row"], l["col"]]
            diffs.append(abs(a / 255.0 - l["analytic_quality"]))
            zero_cells += int(a == 0)
    all_labels = [l for u in ds.units for l in u.labels]
    shapes = sorted(set(tuple(u.views.shape[1:]) for u in ds.units if u.views.shape[0]))
    units_per_split = {}
    for u in ds.units:
        units_per_split[u.split] = units_per_split.get(u.split, 0) + 1
    stats = {
        "created": now_utc(),
        "data_dirs": [os.path.abspath(d) for d in data_dirs],
        "datagen": [{k: m[k] for k in ("format", "layout", "view", "depth_offsets", "seed",
                                       "objects", "conditions", "scenes", "views_per_scene",
                                       "random_grasps", "quality_model") if k in m}
                    for m in metas],
        "layout": layout,
        "units_used": [{"dir": os.path.abspath(d), "unit": u} for _, d, u in unit_list],
        "units": len(unit_list),
        "view_shapes": [list(s) for s in shapes],
        "views": sum(u.views.shape[0] for u in ds.units),
        "labels": len(all_labels),
        "views_per_split": views_by_split,
        "units_per_split": units_per_split,
        "splits": {"all": summarise_labels(all_labels),
                   **{k: summarise_labels(v) for k, v in ds.labels.items()}},
        "split_rule": {"val_scenes": "scene %% %d == %d" % (
            cfg["split"]["val_scene_modulo"], cfg["split"]["val_scene_remainder"]),
            "heldout_objects": list(cfg["split"]["heldout_objects"] or [])},
        "checks": {"units_with_several_scenes": ds.scene_conflicts,
                   "units_without_views": ds.empty_units,
                   "views_without_labels": len(set(ds.view_info) - set(
                       l["key"] for u in ds.units for l in u.labels)),
                   "max_abs_analytic_npy_vs_column": max(diffs) if diffs else None,
                   "labels_on_zero_analytic_cell": zero_cells},
    }
    write_json(os.path.join(outdir, "stats.json"), stats)
    s = stats["splits"]
    log("[stats] %d units, %d views %s, %d labels (success %.3f); train %d, val_scenes %d, "
        "heldout_objects %d, excluded %d labels; analytic npy vs column max diff %s"
        % (stats["units"], stats["views"], views_by_split, stats["labels"],
           s["all"]["success_rate"] or 0, s["train"]["labels"], s["val_scenes"]["labels"],
           s["heldout_objects"]["labels"], s["excluded"]["labels"],
           fmt(stats["checks"]["max_abs_analytic_npy_vs_column"])))
    runlog(stage="stats", event="done", units=stats["units"], views=stats["views"],
           labels=stats["labels"])
    return stats, ds


def dataset_from_stats(stats, cfg):
    dirs = {}
    unit_list = []
    for e in stats["units_used"]:
        i = dirs.setdefault(e["dir"], len(dirs))
        unit_list.append((i, e["dir"], e["unit"]))
    return Dataset(cfg, unit_list, stats["layout"])


# ----------------------------------------------------------------------------
# main


def load_config(path, quick):
    cfg = copy.deepcopy(DEFAULTS)
    quick_over = {}
    if path:
        with open(path) as f:
            user = load_yaml_text(f.read()) or {}
        quick_over = user.pop("quick", {}) or {}
        check_keys(user, DEFAULTS)
        check_keys(quick_over, DEFAULTS, "quick.")
        cfg = deep_merge(cfg, user)
    if quick:
        cfg = deep_merge(cfg, quick_over)
    cfg["quick"] = bool(quick)
    check_channels(cfg["model"]["channels"])
    if cfg["finetune"]["combine"] not in ("replace", "residual"):
        raise SystemExit("finetune.combine: '%s' (expected replace or residual)"
                         % cfg["finetune"]["combine"])
    if cfg["export"]["combine"] not in ("replace", "mean"):
        raise SystemExit("export.combine: '%s' (expected replace or mean)"
                         % cfg["export"]["combine"])
    if (cfg["finetune"]["combine"] == "residual" and cfg["export"]["model"] == "finetune"
            and cfg["export"]["combine"] != "replace"):
        raise SystemExit("export.combine: '%s' with a residual fine-tuned network (it is "
                         "exported as combine residual; set replace)" % cfg["export"]["combine"])
    w = cfg["export"]["mean_weight"]
    if not (isinstance(w, (int, float)) and not isinstance(w, bool) and 0 < w <= 1):
        raise SystemExit("export.mean_weight: %r (expected a number in (0, 1])" % (w,))
    if cfg["finetune"]["select"] not in ("last", "best_val_auc"):
        raise SystemExit("finetune.select: '%s' (expected last or best_val_auc)"
                         % cfg["finetune"]["select"])
    return cfg


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__[__doc__.index("Stages"):])
    p.add_argument("--data", action="append", default=[],
                   help="gads-datagen output directory (repeatable; needed for the stats stage)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--config", default=os.path.join(here, "train_config.yaml"))
    p.add_argument("--quick", action="store_true", help="apply the config's quick: section")
    p.add_argument("--stage", default="all", choices=["all"] + STAGES)
    p.add_argument("--stem", default=None, help="export stem (default OUTDIR/<export.stem>)")
    args = p.parse_args(argv)

    cfg = load_config(args.config, args.quick)
    import torch
    torch.set_num_threads(int(cfg["threads"]))
    try:
        torch.set_num_interop_threads(int(cfg["threads"]))
    except RuntimeError:
        pass
    os.makedirs(args.out, exist_ok=True)
    runlog = RunLog(os.path.join(args.out, "train_log.jsonl"))
    stem = args.stem or os.path.join(args.out, cfg["export"]["stem"])
    cfg_file = os.path.join(args.out, "config_used.json")
    if os.path.isfile(cfg_file):
        with open(cfg_file) as f:
            prev = json.load(f)
        if config_hash(prev) != config_hash(cfg):
            log("warning: the config differs from the one %s was started with (%s); finished "
                "stages are kept, resumed ones refuse a different config" % (args.out,
                                                                              cfg_file))
    else:
        write_json(cfg_file, cfg)

    stages = STAGES if args.stage == "all" else [args.stage]
    outputs = {"stats": os.path.join(args.out, "stats.json"),
               "pretrain": os.path.join(args.out, "pretrain.pt"),
               "finetune": os.path.join(args.out, "finetune.pt"),
               "validate": os.path.join(args.out, "validation.json"),
               "export": stem + ".yaml"}
    t_all = time.time()
    stats = None
    ds = None
    timings = {}
    for stage in stages:
        if os.path.isfile(outputs[stage]):
            log("[%s] skipped: %s exists" % (stage, outputs[stage]))
            timings[stage] = "skipped"
            continue
        t0 = time.time()
        if stage == "stats":
            if not args.data:
                raise SystemExit("the stats stage needs --data DIR")
            stats, ds = stats_stage(args.data, cfg, args.out, runlog)
        else:
            for need in STAGES[:STAGES.index(stage)]:
                if not os.path.isfile(outputs[need]):
                    raise SystemExit("[%s] needs the %s stage's %s" % (stage, need,
                                                                       outputs[need]))
            if stats is None:
                with open(outputs["stats"]) as f:
                    stats = json.load(f)
            if ds is None:
                ds = dataset_from_stats(stats, cfg)
            if stage == "pretrain":
                train_stage("pretrain", ds, cfg, args.out, runlog, None)
            elif stage == "finetune":
                init = torch.load(outputs["pretrain"])["model"]
                train_stage("finetune", ds, cfg, args.out, runlog, init)
            elif stage == "validate":
                validate_stage(ds, cfg, args.out, runlog)
            elif stage == "export":
                with open(outputs["validate"]) as f:
                    validation = json.load(f)
                export_stage(ds, cfg, args.out, stats, validation, runlog, stem)
        timings[stage] = time.time() - t0
        log("[%s] done in %.1f s" % (stage, timings[stage]))
        runlog(stage=stage, event="timing", seconds=timings[stage])
    log("total %.1f s (%s)" % (time.time() - t_all, ", ".join(
        "%s %s" % (k, v if isinstance(v, str) else "%.1fs" % v) for k, v in timings.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
