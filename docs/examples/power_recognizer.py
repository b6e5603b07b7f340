"""A recognizer written outside comanip, scored by `comanip score`
(docs/scoring.md): the naive projected-power baseline in plain Python.

For each partner and sample, the power of the partner's horizontal force F
and handle velocity v projected on the direction u of each goal from the
handle, p = (F.u)(v.u); the label is the goal of largest power, or idle when
no power exceeds THRESHOLD watts. Writes one row per change of label:

    python power_recognizer.py DATASET_DIR predictions.csv

Needs pyarrow (any version from 15 on) and numpy.
"""
import csv
import json
import os
import sys

import numpy as np
import pyarrow.parquet as pq

THRESHOLD = 0.05  # W


def main(data, out):
    with open(os.path.join(data, "manifest.json")) as f:
        manifest = json.load(f)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "t", "partner", "label"])
        for trial in manifest["trials"]:
            goals = np.array([g["position"] for g in trial["goals"]])
            tab = pq.read_table(os.path.join(data, "trials", trial["id"] + ".parquet"))
            t = tab.column("t").to_numpy()
            for k in (1, 2):
                col = lambda n: tab.column(n).to_numpy()
                force = np.stack([col(f"f{k}_x"), col(f"f{k}_y")], axis=1)
                vel = np.stack([col(f"v{k}_x"), col(f"v{k}_y")], axis=1)
                pos = np.stack([col(f"p{k}_x"), col(f"p{k}_y")], axis=1)
                last = None
                for i in range(len(t)):
                    if len(goals) == 0:
                        label = "idle"
                    else:
                        u = goals - pos[i]
                        u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-9)
                        power = (u @ force[i]) * (u @ vel[i])
                        g = int(np.argmax(power))
                        label = f"g{g + 1}" if power[g] > THRESHOLD else "idle"
                    if label != last:
                        w.writerow([trial["id"], repr(float(t[i])), k, label])
                        last = label


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
