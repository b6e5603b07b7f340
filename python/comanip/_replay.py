"""3-D replay of one trial as a Rerun recording (``.rrd``).

``comanip.replay(data_dir, trial_id, out="trial.rrd", model=None)`` or
``python -m comanip.replay --data DIR --trial ID --out FILE.rrd [--model MODEL.json]``
writes one trial of a dataset (``docs/dataset-format.md``) as a Rerun
recording: the tray (a box posed by ``tray_x/y/z``, ``tray_qw/qx/qy/qz``),
the two handles, the two people (a capsule and a head standing behind their
handle, outward along the tray axis), the force arrows at the handles
(``f1_*``, ``f2_*``), the goals of the manifest, the true intent and phase
of each partner (``truth_*``, when the dataset has truth) and, with
``model``, the intent :class:`comanip.OnlineRecognizer` recognizes over the
trial. The Rerun timeline is the trial time ``t`` (a duration, s).

Needs the Rerun SDK: ``pip install 'comanip[replay]'``; open the file with
``rerun FILE.rrd`` (the viewer ships with the ``rerun-sdk`` wheel).

Entity paths (``world`` is z up, the dataset's world frame, metres):

* ``world/table``, ``world/goals``, ``world/goals/areas`` - static;
* ``world/tray`` (a ``Transform3D`` per sample, the box static),
  ``world/handles`` (2 points per sample), ``world/forces/f1`` and
  ``world/forces/f2`` (an arrow per sample, ``FORCE_SCALE`` m per N),
  ``world/person1`` / ``world/person2`` (a ``Transform3D`` per sample, the
  static shapes ``.../body`` and ``.../head`` under it), ``world/arms``;
* ``truth/intent1`` ... ``truth/phase2`` (scalar codes per sample, as in the
  file) and ``truth/events`` (a text line at every change);
* ``recognized/intent1``, ``recognized/intent2`` (codes per sample: 0 idle,
  i goal g_i) and ``recognized/events``;
* ``trial`` - a static markdown document of the manifest entry.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import ComanipError
from .dataset import read_manifest

PathLike = Union[str, "os.PathLike[str]"]

#: Length of a force arrow per newton, m/N (10 N is a 0.2 m arrow).
FORCE_SCALE = 0.02

#: The rig defaults of ``sim/src/params.rs`` (``RigParams::default``), used
#: when the manifest's study does not say otherwise.
DEFAULT_RIG = {
    "tray_size": [0.40, 0.60, 0.03],
    "handle_offset": 0.33,
    "table_height": 0.75,
    "table_size": [0.8, 1.0],
}
DEFAULT_ARRIVAL_RADIUS = 0.15

#: ``truth_phase*`` codes (``recording::Phase::code``).
PHASE_NAMES = {0: "rest", 1: "lift", 2: "negotiate", 3: "navigate", 4: "release", 5: "hold"}

TRAY_COLUMNS = ["tray_x", "tray_y", "tray_z", "tray_qw", "tray_qx", "tray_qy", "tray_qz"]
TRUTH_COLUMNS = ["truth_intent1", "truth_phase1", "truth_intent2", "truth_phase2"]

# The people: standing this far behind their handle (body axis), m.
BODY_BEHIND = 0.28
BODY_RADIUS = 0.16
BODY_TOP = 1.42  # top of the body capsule, m above the floor
HEAD_RADIUS = 0.11
SHOULDER_Z = 1.30
SHOULDER_HALF_WIDTH = 0.18

COLORS = {1: [230, 90, 60], 2: [60, 120, 230]}


def _intent_name(code: int) -> str:
    return "idle" if int(code) == 0 else f"g{int(code)}"


def _rig_and_radius(manifest: Dict[str, Any]) -> Tuple[Dict[str, Any], float]:
    """The rig geometry and the goals' arrival radius of the manifest's study (defaults otherwise)."""
    rig = dict(DEFAULT_RIG)
    radius = DEFAULT_ARRIVAL_RADIUS
    text = manifest.get("study")
    if manifest.get("source") != "simulate" or not isinstance(text, str):
        return rig, radius
    try:
        import tomllib  # Python 3.11+
    except ImportError:  # pragma: no cover - Python 3.10
        try:
            import tomli as tomllib  # type: ignore[no-redef]
        except ImportError:
            return rig, radius
    try:
        study = tomllib.loads(text)
    except Exception:  # the Rust reader accepted it; a TOML dialect difference keeps the defaults
        return rig, radius
    r = study.get("rig", {})
    for k in rig:
        if k in r:
            rig[k] = r[k]
    radius = float(study.get("goals", {}).get("arrival_radius", radius))
    return rig, radius


def _load(data_dir: PathLike, trial_id: str) -> Tuple[Dict[str, Any], Dict[str, Any], Dict[str, np.ndarray]]:
    """The manifest, the trial's entry and its columns, checked by the Rust reader."""
    if not isinstance(trial_id, str) or not trial_id:
        raise ComanipError(f"trial_id={trial_id!r}: expected a trial id of the manifest")
    root = os.fspath(data_dir)
    manifest = read_manifest(root)  # ComanipError: no such dataset folder, bad manifest, ...
    by_id = {m["id"]: m for m in manifest["trials"]}
    if trial_id not in by_id:
        known = ", ".join(list(by_id)[:5]) + (", ..." if len(by_id) > 5 else "")
        raise ComanipError(
            f"{Path(root) / 'manifest.json'}: no trial {trial_id!r} in the dataset (its trials: {known or 'none'})"
        )
    cols = {k: np.asarray(v) for k, v in dict(_core.load_trial(root, trial_id)).items()}
    missing = [c for c in TRAY_COLUMNS if c not in cols or not np.all(np.isfinite(cols[c]))]
    if missing:
        raise ComanipError(
            f"{Path(root) / 'trials' / (trial_id + '.parquet')}: the trial has no tray pose "
            f"(column `{missing[0]}` is null); the replay needs {', '.join(TRAY_COLUMNS)}"
        )
    return manifest, by_id[trial_id], cols


def _yaw(qw: np.ndarray, qx: np.ndarray, qy: np.ndarray, qz: np.ndarray) -> np.ndarray:
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def _changes(codes: np.ndarray) -> np.ndarray:
    """Indices where a code sequence starts or changes."""
    codes = np.asarray(codes)
    if codes.size == 0:
        return np.zeros(0, dtype=np.int64)
    return np.concatenate([[0], np.flatnonzero(codes[1:] != codes[:-1]) + 1])


def _trial_markdown(data_dir: str, meta: Dict[str, Any], n: int, model: Optional[str]) -> str:
    lines = [f"# Trial `{meta['id']}`", "", f"dataset `{data_dir}`, dyad `{meta['dyad']}`, {n} samples", ""]
    for k, p in enumerate(meta["partners"], start=1):
        goal = "-" if p["goal"] is None else f"g{p['goal']}"
        lines.append(f"* partner {k}: {p['importance']}, goal {goal}")
    oc = meta["outcome"]
    reached = "none" if oc["reached_goal"] is None else f"g{oc['reached_goal']}"
    conceded = ", ".join("-" if c is None else f"{c:.2f} s" for c in oc["conceded_at"])
    lines.append(f"* reached goal: {reached}; timed out: {oc['timed_out']}; conceded at (partner 1, 2): {conceded}")
    lines.append(f"* start beep at {meta['beep_time']:.3f} s")
    if model is not None:
        lines.append(f"* recognizer model: `{model}`")
    return "\n".join(lines) + "\n"


def _blueprint(rr: Any, with_truth: bool, with_model: bool) -> Any:
    rrb = rr.blueprint
    plots: List[Any] = []
    if with_truth:
        plots.append(rrb.TimeSeriesView(origin="truth", name="true intent and phase"))
    if with_model:
        plots.append(rrb.TimeSeriesView(origin="recognized", name="recognized intent"))
    texts = [rrb.TextDocumentView(origin="trial", name="trial")]
    if with_truth or with_model:
        texts.append(rrb.TextLogView(origin="/", name="events"))
    right = rrb.Vertical(*(plots + texts))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                origin="world",
                name="tray carrying",
                # From behind the start table, the goals ahead (+x).
                eye_controls=rrb.EyeControls3D(
                    position=[-2.2, -2.6, 2.6], look_target=[1.0, 0.0, 0.5], eye_up=[0.0, 0.0, 1.0]
                ),
            ),
            right,
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def _write(
    rr: Any,
    tmp: str,
    data_dir: str,
    manifest: Dict[str, Any],
    meta: Dict[str, Any],
    cols: Dict[str, np.ndarray],
    recognized: Optional[np.ndarray],
    model: Optional[str],
) -> None:
    t = np.asarray(cols["t"], dtype=np.float64)
    n = t.size
    rig, arrival_radius = _rig_and_radius(manifest)
    has_truth = bool(meta.get("has_truth")) and all(c in cols for c in TRUTH_COLUMNS)

    rec = rr.RecordingStream("comanip_replay", recording_id=f"{meta['id']}", send_properties=False)
    rec.save(tmp, default_blueprint=_blueprint(rr, has_truth, recognized is not None))

    def times() -> List[Any]:
        return [rr.TimeColumn("t", duration=t)]

    def send(path: str, columns: Any) -> None:
        rr.send_columns(path, indexes=times(), columns=columns, recording=rec)

    # --- static scene -----------------------------------------------------
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    th = float(rig["table_height"])
    ts = rig["table_size"]
    rec.log(
        "world/table",
        rr.Boxes3D(half_sizes=[[0.5 * ts[0], 0.5 * ts[1], 0.5 * th]], centers=[[0.0, 0.0, 0.5 * th]],
                   colors=[[150, 120, 90]], fill_mode="solid"),
        static=True,
    )
    goals = meta.get("goals") or []
    if goals:
        gp = np.array([[g["position"][0], g["position"][1], 0.0] for g in goals])
        rec.log(
            "world/goals",
            rr.Points3D(gp, radii=0.05, labels=[g["name"] for g in goals], colors=[[40, 170, 80]]),
            static=True,
        )
        a = np.linspace(0.0, 2.0 * math.pi, 49)
        rings = [
            np.column_stack([x + arrival_radius * np.cos(a), y + arrival_radius * np.sin(a), np.zeros_like(a)])
            for x, y, _ in gp
        ]
        rec.log("world/goals/areas", rr.LineStrips3D(rings, radii=0.008, colors=[[40, 170, 80]]), static=True)
    rec.log("trial", rr.TextDocument(_trial_markdown(data_dir, meta, n, model), media_type="text/markdown"),
            static=True)

    # --- tray ---------------------------------------------------------------
    ts3 = rig["tray_size"]
    rec.log(
        "world/tray",
        rr.Boxes3D(half_sizes=[[0.5 * ts3[0], 0.5 * ts3[1], 0.5 * ts3[2]]], colors=[[200, 170, 110]],
                   fill_mode="solid"),
        static=True,
    )
    pos = np.column_stack([cols["tray_x"], cols["tray_y"], cols["tray_z"]])
    quat = np.column_stack([cols["tray_qx"], cols["tray_qy"], cols["tray_qz"], cols["tray_qw"]])  # xyzw
    send("world/tray", rr.Transform3D.columns(translation=pos, quaternion=quat))

    # --- handles, forces ------------------------------------------------------
    p = {k: np.column_stack([cols[f"p{k}_x"], cols[f"p{k}_y"], cols[f"p{k}_z"]]) for k in (1, 2)}
    f = {k: np.column_stack([cols[f"f{k}_x"], cols[f"f{k}_y"], cols[f"f{k}_z"]]) for k in (1, 2)}
    handles = np.stack([p[1], p[2]], axis=1).reshape(-1, 3)  # sample-major: p1, p2, p1, p2, ...
    rec.log("world/handles", rr.Points3D.from_fields(radii=0.025, colors=[COLORS[1], COLORS[2]]), static=True)
    send("world/handles", rr.Points3D.columns(positions=handles).partition([2] * n))
    for k in (1, 2):
        rec.log(f"world/forces/f{k}", rr.Arrows3D.from_fields(colors=[COLORS[k]], radii=0.01), static=True)
        send(f"world/forces/f{k}", rr.Arrows3D.columns(origins=p[k], vectors=FORCE_SCALE * f[k]))

    # --- people -----------------------------------------------------------------
    yaw = _yaw(cols["tray_qw"], cols["tray_qx"], cols["tray_qy"], cols["tray_qz"])
    centre = pos[:, :2]
    arms = []
    for k in (1, 2):
        out = p[k][:, :2] - centre
        norm = np.linalg.norm(out, axis=1, keepdims=True)
        # Handle k's side of the tray axis in the tray frame (handle 1 at -y): the fallback direction.
        side = -1.0 if k == 1 else 1.0
        fallback = side * np.column_stack([-np.sin(yaw), np.cos(yaw)])
        out = np.where(norm > 1e-6, out / np.maximum(norm, 1e-9), fallback)
        body = p[k][:, :2] + BODY_BEHIND * out
        body3 = np.column_stack([body, np.zeros(n)])
        half = 0.5 * yaw
        q = np.column_stack([np.zeros(n), np.zeros(n), np.sin(half), np.cos(half)])  # facing as the tray
        send(f"world/person{k}", rr.Transform3D.columns(translation=body3, quaternion=q))
        rec.log(
            f"world/person{k}/body",
            rr.Capsules3D(lengths=[BODY_TOP - 2 * BODY_RADIUS], radii=[BODY_RADIUS],
                          translations=[[0.0, 0.0, BODY_RADIUS]], colors=[COLORS[k]],
                          labels=[f"partner {k}"], fill_mode="solid"),
            static=True,
        )
        rec.log(
            f"world/person{k}/head",
            rr.Ellipsoids3D(half_sizes=[[HEAD_RADIUS] * 3], centers=[[0.0, 0.0, BODY_TOP + HEAD_RADIUS + 0.02]],
                            colors=[COLORS[k]], fill_mode="solid"),
            static=True,
        )
        # The arm: from the shoulder on the tray's side to the handle.
        shoulder = np.column_stack([body - SHOULDER_HALF_WIDTH * out, np.full(n, SHOULDER_Z)])
        arms.append(np.stack([shoulder, p[k]], axis=1))  # (n, 2, 3)
    strips = np.stack(arms, axis=1)  # (n, 2 arms, 2 points, 3)
    rec.log("world/arms", rr.LineStrips3D.from_fields(radii=0.03, colors=[COLORS[1], COLORS[2]]), static=True)
    send("world/arms", rr.LineStrips3D.columns(strips=strips.reshape(-1, 2, 3)).partition([2] * n))

    # --- intent time series -------------------------------------------------------
    def series(prefix: str, codes: Dict[str, np.ndarray], namer: Dict[str, Any]) -> None:
        events_t: List[float] = []
        events: List[str] = []
        for name, c in codes.items():
            c = np.asarray(c)
            k = int(name[-1])
            rec.log(f"{prefix}/{name}", rr.SeriesLines(colors=[COLORS[k]], names=[name]), static=True)
            send(f"{prefix}/{name}", rr.Scalars.columns(scalars=c.astype(np.float64)))
            for i in _changes(c):
                events_t.append(float(t[i]))
                events.append(f"partner {k}: {namer[name](c[i])}")
        order = np.argsort(np.asarray(events_t), kind="stable")
        if events:
            rr.send_columns(
                f"{prefix}/events",
                indexes=[rr.TimeColumn("t", duration=np.asarray(events_t)[order])],
                columns=rr.TextLog.columns(text=[events[i] for i in order]),
                recording=rec,
            )

    if has_truth:
        series(
            "truth",
            {c[len("truth_"):]: cols[c] for c in TRUTH_COLUMNS},
            {
                "intent1": lambda v: f"true intent {_intent_name(v)}",
                "intent2": lambda v: f"true intent {_intent_name(v)}",
                "phase1": lambda v: f"phase {PHASE_NAMES.get(int(v), int(v))}",
                "phase2": lambda v: f"phase {PHASE_NAMES.get(int(v), int(v))}",
            },
        )
    if recognized is not None:
        series(
            "recognized",
            {"intent1": recognized[:, 0], "intent2": recognized[:, 1]},
            {
                "intent1": lambda v: f"recognized intent {_intent_name(v)}",
                "intent2": lambda v: f"recognized intent {_intent_name(v)}",
            },
        )
    rec.flush()
    rec.disconnect()


def replay(
    data_dir: PathLike,
    trial_id: str,
    out: PathLike = "trial.rrd",
    model: Optional[PathLike] = None,
) -> Path:
    """Writes trial ``trial_id`` of the dataset ``data_dir`` as a Rerun recording ``out``.

    With ``model`` (a model file of ``comanip train``), also the intents
    :class:`comanip.OnlineRecognizer` recognizes over the trial (with the
    trial's goals). The file is written to a temporary file beside ``out``
    and renamed when complete: on an error (:class:`ComanipError`: missing
    dataset folder, unknown trial, a trial without the tray pose, a bad
    model, ...) no file is left at ``out``. Returns the path written.
    """
    try:
        import rerun as rr
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError("comanip.replay needs the Rerun SDK: pip install 'comanip[replay]'") from e
    data = os.fspath(data_dir)
    manifest, meta, cols = _load(data, trial_id)
    out_path = Path(os.fspath(out))
    if out_path.suffix != ".rrd":
        raise ComanipError(f"out={str(out_path)!r}: expected a .rrd file name")
    if not out_path.parent.is_dir():
        raise ComanipError(f"{out_path}: no such folder {str(out_path.parent)!r}")
    if out_path.is_dir():
        raise ComanipError(f"{out_path}: is a folder")

    recognized = None
    model_s = None
    if model is not None:
        from .recognizer import OnlineRecognizer

        model_s = os.fspath(model)
        goals = [(g["position"][0], g["position"][1]) for g in (meta.get("goals") or [])]
        if not goals:
            raise ComanipError(f"trial {trial_id!r}: the recording has no goals, nothing to recognize")
        rec = OnlineRecognizer(model_s, goals=goals)
        rate = float(manifest["sample_rate_hz"])
        if abs(rec.sample_rate_hz - rate) > 1e-9 * rate:
            raise ComanipError(
                f"{model_s}: the model was trained at {rec.sample_rate_hz} Hz, the dataset is at {rate} Hz"
            )
        recognized = np.asarray(rec.run(cols))

    tmp = out_path.with_name(f".{out_path.name}.tmp-{os.getpid()}")
    try:
        _write(rr, str(tmp), data, manifest, meta, cols, recognized, model_s)
        os.replace(tmp, out_path)
    except BaseException:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
        raise
    return out_path


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m comanip.replay",
        description="Write one trial of a comanip dataset as a Rerun recording (.rrd); open it with `rerun FILE.rrd`.",
    )
    ap.add_argument("--data", required=True, help="dataset directory (manifest.json + trials/)")
    ap.add_argument("--trial", required=True, help="trial id of the manifest, e.g. t0000")
    ap.add_argument("--out", default="trial.rrd", help="output .rrd file (default: trial.rrd)")
    ap.add_argument("--model", default=None, help="recognizer model of `comanip train`: adds the recognized intent")
    a = ap.parse_args(argv)
    try:
        path = replay(a.data, a.trial, out=a.out, model=a.model)
    except ComanipError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {path} (trial {a.trial} of {a.data}); open it with `rerun {path}`")
    return 0

