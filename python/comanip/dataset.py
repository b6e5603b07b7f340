"""Datasets: simulate a study, read a dataset directory into a frame."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _core
from ._core import ComanipError

PathLike = Union[str, "os.PathLike[str]"]

#: The handle columns of partner 1 then 2 (force, position, velocity; x y z),
#: the order :class:`comanip.OnlineRecognizer` takes a sample in.
HANDLE_COLUMNS: List[str] = [
    f"{s}{k}_{a}" for k in (1, 2) for s in ("f", "p", "v") for a in ("x", "y", "z")
]

#: The columns of a trial file (``docs/dataset-format.md``), in file order.
FILE_COLUMNS: List[str] = (
    ["trial", "t"]
    + HANDLE_COLUMNS
    + ["tray_x", "tray_y", "tray_z", "tray_qw", "tray_qx", "tray_qy", "tray_qz"]
    + ["imu_ax", "imu_ay", "imu_az", "imu_wx", "imu_wy", "imu_wz"]
    + ["truth_intent1", "truth_phase1", "truth_intent2", "truth_phase2"]
)


def _study(study: Optional[PathLike]) -> Optional[str]:
    return None if study is None else os.fspath(study)


def _check_nonneg(name: str, v: Optional[int]) -> None:
    if v is not None and (not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 0):
        raise ComanipError(f"{name}={v!r}: expected an integer >= 0")


def simulate(
    out: PathLike,
    study: Optional[PathLike] = None,
    trials: Optional[int] = None,
    seed: Optional[int] = 2023,
    jobs: Optional[int] = None,
    force: bool = False,
) -> Dict[str, Any]:
    """Simulates a study into the dataset directory ``out``, as ``comanip simulate``.

    ``study`` is a study TOML file or ``"builtin:NAME"`` (``builtin:icmi23``,
    ``builtin:quick``, ...; default: icmi23); ``trials`` the first N
    interactions (default: all); ``seed`` the study seed (``None``: the
    study's own); ``jobs`` worker threads (default: the cores); ``force``
    replaces an existing dataset. The GIL is released while it runs.
    Returns the run summary (trials, timed_out, simulated_seconds,
    wall_seconds, bytes).
    """
    _check_nonneg("seed", seed)
    _check_nonneg("trials", trials)
    _check_nonneg("jobs", jobs)
    return dict(
        _core.simulate(
            os.fspath(out), study=_study(study), trials=trials, seed=seed, jobs=jobs, force=force
        )
    )


def simulate_trial(
    study: Optional[PathLike] = None,
    index: int = 0,
    seed: Optional[int] = 2023,
    with_meta: bool = False,
) -> Union[Dict[str, np.ndarray], Tuple[Dict[str, np.ndarray], Dict[str, Any]]]:
    """Simulates trial ``index`` of ``study`` in memory.

    Returns a dict of numpy arrays named as the dataset file's columns
    (``t``, ``f1_x`` ... ``v2_z``, ``tray_*``, ``imu_*`` float64,
    ``truth_*`` uint8), the same values a dataset run writes for this
    trial; with ``with_meta=True`` also the trial's manifest entry.
    """
    _check_nonneg("index", index)
    _check_nonneg("seed", seed)
    cols, meta = _core.simulate_trial(study=_study(study), index=index, seed=seed)
    cols = dict(cols)
    if with_meta:
        return cols, json.loads(meta)
    return cols


def read_manifest(path: PathLike) -> Dict[str, Any]:
    """The manifest of the dataset at ``path``, opened (and checked) by the Rust reader."""
    return json.loads(_core.read_manifest(os.fspath(path)))


def _trial_fields(meta: Dict[str, Any]) -> Dict[str, Any]:
    """The manifest's per-trial fields, flattened into column values."""
    out: Dict[str, Any] = {"index": meta["index"], "dyad": meta["dyad"]}
    for k, p in enumerate(meta["partners"], start=1):
        out[f"partner{k}_importance"] = p["importance"]
        out[f"partner{k}_goal"] = p["goal"]
    out["beep_time"] = meta["beep_time"]
    out["n_samples"] = meta["n_samples"]
    oc = meta["outcome"]
    out["reached_goal"] = oc["reached_goal"]
    out["timed_out"] = oc["timed_out"]
    for k, c in enumerate(oc["conceded_at"], start=1):
        out[f"conceded_at{k}"] = c
    out["has_truth"] = meta["has_truth"]
    return out


#: The per-trial columns :func:`read_dataset` adds from the manifest.
MANIFEST_COLUMNS: List[str] = [
    "index",
    "dyad",
    "partner1_importance",
    "partner1_goal",
    "partner2_importance",
    "partner2_goal",
    "beep_time",
    "n_samples",
    "reached_goal",
    "timed_out",
    "conceded_at1",
    "conceded_at2",
    "has_truth",
]


def read_dataset(
    path: PathLike,
    backend: str = "pandas",
    columns: Optional[List[str]] = None,
    trials: Optional[List[str]] = None,
) -> Any:
    """Reads a dataset directory (``manifest.json`` + ``trials/*.parquet``).

    Returns one frame of all trials in manifest order: the trial files'
    columns (``trial``, ``t``, the signals; or only ``columns``) followed by
    the manifest's per-trial fields (:data:`MANIFEST_COLUMNS`). ``backend``
    is ``"pandas"`` (default), ``"polars"`` or ``"arrow"`` (a
    ``pyarrow.Table``). The manifest is opened and checked by the Rust
    reader (errors are :class:`ComanipError` naming the file); the Parquet
    files are read by pyarrow (``pip install comanip[pandas]``).
    """
    if backend not in ("pandas", "polars", "arrow"):
        raise ComanipError(f"backend={backend!r}: expected 'pandas', 'polars' or 'arrow'")
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError(
            "read_dataset needs pyarrow: pip install 'comanip[pandas]' or 'comanip[polars]'"
        ) from e
    root = Path(os.fspath(path))
    manifest = read_manifest(root)
    metas = manifest["trials"]
    if trials is not None:
        by_id = {m["id"]: m for m in metas}
        missing = [t for t in trials if t not in by_id]
        if missing:
            raise ComanipError(f"{root / 'manifest.json'}: no trial {missing[0]!r} in the dataset")
        metas = [by_id[t] for t in trials]
    cols = None
    if columns is not None:
        unknown = [c for c in columns if c not in FILE_COLUMNS and c not in MANIFEST_COLUMNS]
        if unknown:
            raise ComanipError(f"columns: no column {unknown[0]!r}; the columns are {FILE_COLUMNS + MANIFEST_COLUMNS}")
        cols = ["trial"] + [c for c in columns if c in FILE_COLUMNS and c != "trial"]
    tables = []
    for m in metas:
        f = root / "trials" / f"{m['id']}.parquet"
        t = pq.read_table(f, columns=cols)
        # A file's key-value metadata differs per trial: drop it so the
        # tables concatenate.
        t = t.replace_schema_metadata(None)
        n = t.num_rows
        for name, v in _trial_fields(m).items():
            if columns is not None and name not in columns:
                continue
            t = t.append_column(name, pa.array([v] * n, type=_arrow_type(name, pa)))
        tables.append(t)
    if tables:
        table = pa.concat_tables(tables)
    else:
        table = pa.table({c: [] for c in (cols or FILE_COLUMNS)})
    if backend == "arrow":
        return table
    if backend == "polars":
        import polars as pl

        return pl.from_arrow(table)
    return table.to_pandas()


def _arrow_type(name: str, pa: Any) -> Any:
    if name in ("index", "n_samples"):
        return pa.int64()
    if name in ("partner1_goal", "partner2_goal", "reached_goal"):
        return pa.int64()
    if name in ("beep_time", "conceded_at1", "conceded_at2"):
        return pa.float64()
    if name in ("timed_out", "has_truth"):
        return pa.bool_()
    return pa.string()


def train_model(
    data: PathLike,
    out: PathLike,
    model: str = "adaboost",
    feature_set: str = "1",
    window: int = 60,
    reduce: str = "auto",
    labels: str = "pipeline",
    seed: int = 0,
    strength_horizon: float = 0.0,
) -> str:
    """Trains an intent recognizer on the dataset ``data`` and writes the model file ``out``.

    The same pipeline as ``comanip train`` (``model``: adaboost, svm, forest
    or mlp). Returns the one-line summary ``comanip train`` prints.
    """
    if window < 1:
        raise ComanipError(f"window={window}: expected at least 1 sample")
    if seed < 0:
        raise ComanipError(f"seed={seed}: expected a seed >= 0")
    return _core.train_model(
        os.fspath(data),
        os.fspath(out),
        model=model,
        feature_set=feature_set,
        window=window,
        reduce=reduce,
        labels=labels,
        seed=seed,
        strength_horizon=strength_horizon,
    )
