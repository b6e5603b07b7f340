#!/usr/bin/env python3
"""Compare comanip's classifiers with scikit-learn on the same windows.

Reads the windows CSV exported by `comanip features`
(header `trial,participant,split,label,<features...>`), standardises the
features and reduces them with LDA (both fitted on the training split, as the
recognizer does), writes the reduced train/test matrices to CSV so both sides
train on exactly the same numbers, then:

* trains scikit-learn's one-vs-rest RBF SVC, RandomForestClassifier and
  MLPClassifier (lbfgs) and measures fit time, macro-F1 over the goal classes
  (labels g1..gN) and the time to predict one window;
* runs `classifiers/examples/fit_csv.rs` (ours) on the same files with the
  same hyper-parameters and prints both side by side.

Usage:
    python3 bench/sklearn_compare.py windows.csv [--out DIR] [--no-rust]
    python3 bench/sklearn_compare.py --synthetic windows.csv   # write a test CSV

Only numpy and scikit-learn are needed (`pip install scikit-learn`).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

# One BLAS/OpenMP thread: the comparison is single-model, and oversubscribed
# BLAS threads on a shared 2-core machine only add noise.
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402


def read_windows(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        want = ["trial", "participant", "split", "label"]
        if header[:4] != want:
            sys.exit(f"{path}: line 1: expected header starting with {','.join(want)}, got {','.join(header[:4])}")
        feats = header[4:]
        if not feats:
            sys.exit(f"{path}: line 1: no feature columns")
        trial, split, label, x = [], [], [], []
        for ln, row in enumerate(r, start=2):
            if len(row) != len(header):
                sys.exit(f"{path}: line {ln}: {len(row)} fields, expected {len(header)}")
            try:
                x.append([float(v) for v in row[4:]])
            except ValueError as e:
                sys.exit(f"{path}: line {ln}: bad feature value ({e})")
            trial.append(row[0])
            split.append(row[2])
            label.append(row[3])
    return np.array(trial), np.array(split), np.array(label), np.array(x, dtype=float), feats


def synthetic(path, n_trials=400, n_goals=3, seed=7):
    """Windows with class-dependent means, a per-trial offset and noise."""
    rng = np.random.default_rng(seed)
    n_sig = 6
    feats = [f"s{s}_{st}" for s in range(n_sig) for st in ("min", "max", "mean", "std")]
    dirs = 0.45 * rng.normal(size=(n_goals + 1, n_sig))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "participant", "split", "label"] + feats)
        for t in range(n_trials):
            split = "test" if t % 7 == 0 else "train"
            offset = rng.normal(scale=0.6, size=n_sig)
            goal = rng.integers(n_goals)
            for k in range(36):
                c = 0 if k % 3 == 0 else 1 + (goal if rng.random() < 0.8 else rng.integers(n_goals))
                name = "idle" if c == 0 else f"g{c}"
                sig = dirs[c] + offset + rng.normal(scale=1.0, size=(20, n_sig))
                row = np.stack([sig.min(0), sig.max(0), sig.mean(0), sig.std(0)], axis=1).ravel()
                w.writerow([t, t % 2, split, name] + [f"{v:.6g}" for v in row])


def macro_f1_goals(y_true, y_pred):
    goals = sorted(set(c for c in y_true if c.startswith("g")))
    f1s = []
    for g in goals:
        tp = np.sum((y_pred == g) & (y_true == g))
        fp = np.sum((y_pred == g) & (y_true != g))
        fn = np.sum((y_pred != g) & (y_true == g))
        p = tp / (tp + fp) if tp + fp else 0.0
        r = tp / (tp + fn) if tp + fn else 0.0
        f1s.append(2 * p * r / (p + r) if p + r else 0.0)
    return float(np.mean(f1s)) if f1s else float("nan")


def predict_one_time(model, x, reps=300):
    rows = [x[i % len(x)][None, :] for i in range(reps)]
    model.predict(rows[0])
    t = time.perf_counter()
    for r in rows:
        model.predict(r)
    return (time.perf_counter() - t) / reps


def write_reduced(path, groups, labels, z):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["group", "label"] + [f"z{i}" for i in range(z.shape[1])])
        for g, l, row in zip(groups, labels, z):
            w.writerow([g, l] + [repr(float(v)) for v in row])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("windows", help="windows CSV from `comanip features` (or the path to write with --synthetic)")
    ap.add_argument("--synthetic", action="store_true", help="write a synthetic windows CSV and exit")
    ap.add_argument("--out", default="bench/out", help="folder for the reduced matrices")
    ap.add_argument("--no-rust", action="store_true", help="skip running ours")
    ap.add_argument("--tuned", action="store_true", help="also fit ours with the default (tuned) parameters")
    ap.add_argument("--mlp-a", type=float, nargs=2, default=[2.0, 2.0], help="a1 a2 of the MLP shape rule")
    ap.add_argument("--alpha", type=float, default=1e-4, help="scikit-learn MLP alpha (ours: lambda = alpha / n_train)")
    args = ap.parse_args()
    if args.synthetic:
        synthetic(args.windows)
        print(f"wrote {args.windows}")
        return

    from sklearn.discriminant_analysis import LinearDiscriminantAnalysis
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.multiclass import OneVsRestClassifier
    from sklearn.neural_network import MLPClassifier
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    trial, split, label, x, _ = read_windows(args.windows)
    tr, te = split == "train", split == "test"
    if not tr.any() or not te.any():
        sys.exit(f"{args.windows}: need rows with split `train` and `test`")
    scaler = StandardScaler().fit(x[tr])
    lda = LinearDiscriminantAnalysis().fit(scaler.transform(x[tr]), label[tr])
    ztr = lda.transform(scaler.transform(x[tr]))
    zte = lda.transform(scaler.transform(x[te]))
    os.makedirs(args.out, exist_ok=True)
    ftr, fte = os.path.join(args.out, "train.csv"), os.path.join(args.out, "test.csv")
    write_reduced(ftr, trial[tr], label[tr], ztr)
    write_reduced(fte, trial[te], label[te], zte)
    ytr, yte = label[tr], label[te]
    n0 = ztr.shape[1]
    gamma = 1.0 / (n0 * ztr.var())
    n1 = max(1, round(args.mlp_a[0] * n0))
    n2 = max(1, round(args.mlp_a[1] * n1))
    print(f"{len(ytr)} train / {len(yte)} test windows, {x.shape[1]} features -> LDA {n0}; "
          f"SVM C=1 gamma={gamma:.4g}; MLP {n0}-{n1}-{n2}-{len(set(ytr))} alpha={args.alpha}")

    models = {
        "svm": OneVsRestClassifier(SVC(kernel="rbf", C=1.0, gamma=gamma)),
        "forest": RandomForestClassifier(n_estimators=100, random_state=0),
        "mlp": MLPClassifier(hidden_layer_sizes=(n1, n2), solver="lbfgs", alpha=args.alpha, max_iter=200, random_state=0),
    }
    rows = []
    for name, m in models.items():
        t = time.perf_counter()
        m.fit(ztr, ytr)
        fit = time.perf_counter() - t
        f1 = macro_f1_goals(yte, m.predict(zte))
        one = predict_one_time(m, zte)
        rows.append(("sklearn", name, fit, f1, one))
    if not args.no_rust:
        cmd = ["cargo", "run", "--release", "-q", "-p", "classifiers", "--example", "fit_csv", "--",
               ftr, fte, "--svm-scale", repr(float(1.0 / np.sqrt(gamma))), "--svm-c", "1",
               "--mlp-a", repr(args.mlp_a[0]), repr(args.mlp_a[1]), "--mlp-lambda", repr(float(args.alpha / len(ytr)))]
        if args.tuned:
            cmd.append("--tuned")
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            sys.exit(f"fit_csv failed:\n{res.stderr}")
        sys.stderr.write(res.stderr)
        out = res.stdout
        for line in out.splitlines():
            r = json.loads(line)
            rows.append(("comanip", r["model"], r["fit_s"], r["macro_f1_goals"], r["predict_one_s"]))
    print(f"{'impl':8} {'model':12} {'fit [s]':>9} {'F1 goals':>9} {'predict 1 [us]':>15}")
    for impl, name, fit, f1, one in rows:
        print(f"{impl:8} {name:12} {fit:9.3f} {f1:9.4f} {one * 1e6:15.2f}")


if __name__ == "__main__":
    main()
