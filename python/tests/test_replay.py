"""comanip.replay: a trial as a Rerun recording, read back with the Rerun SDK's own reader."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import comanip
from comanip import _core
from comanip._replay import FORCE_SCALE

if sys.version_info < (3, 10):  # rerun-sdk 0.46 needs 3.10 (the [test] extra skips it there)
    pytest.skip("rerun-sdk needs CPython >= 3.10", allow_module_level=True)
from rerun.chunk import RrdReader  # noqa: E402  (a missing rerun-sdk fails here: it is in [test])

STATIC_ENTITIES = {
    "/world",
    "/world/table",
    "/world/goals",
    "/world/goals/areas",
    "/world/person1/body",
    "/world/person1/head",
    "/world/person2/body",
    "/world/person2/head",
    "/trial",
}
SAMPLED_ENTITIES = {
    "/world/tray",
    "/world/handles",
    "/world/forces/f1",
    "/world/forces/f2",
    "/world/person1",
    "/world/person2",
    "/world/arms",
}
TRUTH_ENTITIES = {"/truth/intent1", "/truth/phase1", "/truth/intent2", "/truth/phase2"}
RECOGNIZED_ENTITIES = {"/recognized/intent1", "/recognized/intent2"}


def read_rrd(path):
    """The recording of an .rrd as {entity: {"static": {col: value}, "t": ns array, col: per-row list}}."""
    reader = RrdReader(path)
    recs = reader.recordings()
    assert len(recs) == 1, recs
    out = {}
    for chunk in reader.stream().to_chunks():
        e = out.setdefault(chunk.entity_path, {"static": {}, "t": [], "cols": {}})
        rb = chunk.to_record_batch()
        names = [n for n in rb.schema.names if n not in ("rerun.controls.RowId", "t")]
        if chunk.is_static:
            for n in names:
                e["static"][n] = rb.column(n).to_pylist()[-1]
            continue
        assert chunk.timeline_names == ["t"], chunk.timeline_names
        e["t"].extend(rb.column("t").cast("int64").to_pylist())
        for n in names:
            e["cols"].setdefault(n, []).extend(rb.column(n).to_pylist())
    for e in out.values():
        order = np.argsort(np.asarray(e["t"], dtype=np.int64), kind="stable")
        e["t"] = np.asarray(e["t"], dtype=np.int64)[order]
        e["cols"] = {n: [v[i] for i in order] for n, v in e["cols"].items()}
    return out


def conflict_trial(data):
    """The first trial whose two partners want different goals."""
    m = comanip.read_manifest(data)
    for t in m["trials"]:
        g = [p["goal"] for p in t["partners"]]
        if None not in g and g[0] != g[1]:
            return m, t
    pytest.fail("no conflict trial in the dataset")


def leftovers(folder):
    return sorted(p for p in os.listdir(folder) if ".tmp-" in p)


def test_replay_conflict_trial_round_trip(quick3, tmp_path):
    data, _ = quick3
    m, meta = conflict_trial(data)
    tid = meta["id"]
    out = comanip.replay(data, tid, out=tmp_path / "trial.rrd")
    assert out == tmp_path / "trial.rrd" and out.is_file()
    assert leftovers(tmp_path) == []
    rec = RrdReader(out).recordings()[0]
    assert rec.application_id == "comanip_replay" and rec.recording_id == tid

    got = read_rrd(out)
    cols = _core.load_trial(str(data), tid)
    n = meta["n_samples"]
    t_ns = np.round(cols["t"] * 1e9).astype(np.int64)
    assert len(t_ns) == n

    sampled = SAMPLED_ENTITIES | TRUTH_ENTITIES
    # Every entity path there is (the sampled ones also carry static styling),
    # and the text events.
    assert set(got) == STATIC_ENTITIES | sampled | {"/truth/events"}
    for e in STATIC_ENTITIES:
        assert len(got[e]["t"]) == 0 and got[e]["static"], e
    # One row per sample, at the trial's times, for every sampled entity.
    for e in sampled:
        np.testing.assert_array_equal(got[e]["t"], t_ns, err_msg=e)

    # The values are the trial's.
    tray = np.array([v[0] for v in got["/world/tray"]["cols"]["Transform3D:translation"]])
    np.testing.assert_allclose(tray, np.column_stack([cols["tray_x"], cols["tray_y"], cols["tray_z"]]), atol=1e-5)
    q = np.array([v[0] for v in got["/world/tray"]["cols"]["Transform3D:quaternion"]])
    np.testing.assert_allclose(q, np.column_stack([cols[c] for c in ("tray_qx", "tray_qy", "tray_qz", "tray_qw")]),
                               atol=1e-6)
    handles = got["/world/handles"]["cols"]["Points3D:positions"]
    assert all(len(h) == 2 for h in handles)
    for k in (1, 2):
        p = np.column_stack([cols[f"p{k}_{a}"] for a in "xyz"])
        f = np.column_stack([cols[f"f{k}_{a}"] for a in "xyz"])
        np.testing.assert_allclose(np.array([h[k - 1] for h in handles]), p, atol=1e-5)
        arrows = got[f"/world/forces/f{k}"]["cols"]
        np.testing.assert_allclose(np.array([v[0] for v in arrows["Arrows3D:origins"]]), p, atol=1e-5)
        np.testing.assert_allclose(np.array([v[0] for v in arrows["Arrows3D:vectors"]]), FORCE_SCALE * f, atol=1e-5)
        # The person stands outside the tray, behind its own handle.
        body = np.array([v[0] for v in got[f"/world/person{k}"]["cols"]["Transform3D:translation"]])
        d_body = np.linalg.norm(body[:, :2] - tray[:, :2], axis=1)
        d_handle = np.linalg.norm(p[:, :2] - tray[:, :2], axis=1)
        assert (d_body > d_handle + 0.2).all()
        assert np.allclose(body[:, 2], 0.0)
        # Partner 1 on the -y side of the tray (right handle), partner 2 on +y, at the start.
        assert (body[0, 1] - tray[0, 1]) * (1 if k == 2 else -1) > 0

    # Tray box: the rig's 0.40 x 0.60 x 0.03 m (sim/src/params.rs).
    np.testing.assert_allclose(got["/world/tray"]["static"]["Boxes3D:half_sizes"][0], [0.20, 0.30, 0.015], atol=1e-6)
    # Goals of the manifest, with their names.
    goals = got["/world/goals"]["static"]
    assert goals["Points3D:labels"] == [g["name"] for g in meta["goals"]]
    np.testing.assert_allclose(np.array(goals["Points3D:positions"])[:, :2],
                               np.array([g["position"] for g in meta["goals"]]), atol=1e-5)

    # Truth as scalar series, equal to the file's codes; it is a conflict.
    for c in ("intent1", "phase1", "intent2", "phase2"):
        v = np.array([x[0] for x in got[f"/truth/{c}"]["cols"]["Scalars:scalars"]])
        np.testing.assert_array_equal(v, cols[f"truth_{c}"].astype(np.float64), err_msg=c)
    i1, i2 = cols["truth_intent1"], cols["truth_intent2"]
    assert ((i1 > 0) & (i2 > 0) & (i1 != i2)).any()
    # The text events: one per change of each code, at its time.
    ev = got["/truth/events"]
    changes = sum(1 + int((np.diff(cols[f"truth_{c}"].astype(int)) != 0).sum())
                  for c in ("intent1", "phase1", "intent2", "phase2"))
    assert len(ev["t"]) == changes
    texts = [x[0] for x in ev["cols"]["TextLog:text"]]
    assert f"partner 1: true intent g{meta['partners'][0]['goal']}" in texts
    assert f"partner 2: true intent g{meta['partners'][1]['goal']}" in texts
    assert "partner 1: phase negotiate" in texts
    assert tid in got["/trial"]["static"]["TextDocument:text"][0]


def test_replay_with_recognizer(model_file, tmp_path):
    model, data = model_file
    m, meta = conflict_trial(data)
    tid = meta["id"]
    out = comanip.replay(data, tid, out=tmp_path / "rec.rrd", model=model)
    got = read_rrd(out)
    assert RECOGNIZED_ENTITIES | {"/recognized/events"} <= set(got)
    cols = _core.load_trial(str(data), tid)
    goals = [tuple(g["position"]) for g in meta["goals"]]
    expect = comanip.OnlineRecognizer(model, goals=goals).run(cols)
    t_ns = np.round(cols["t"] * 1e9).astype(np.int64)
    for k in (1, 2):
        e = got[f"/recognized/intent{k}"]
        np.testing.assert_array_equal(e["t"], t_ns)
        v = np.array([x[0] for x in e["cols"]["Scalars:scalars"]])
        np.testing.assert_array_equal(v, expect[:, k - 1].astype(np.float64))
    assert (expect > 0).any()
    # Without a model there is no recognized entity.
    plain = read_rrd(comanip.replay(data, tid, out=tmp_path / "plain.rrd"))
    assert not any(e.startswith("/recognized") for e in plain)


def test_replay_command_line(quick3, tmp_path):
    data, _ = quick3
    _, meta = conflict_trial(data)
    out = tmp_path / "cli.rrd"
    r = subprocess.run(
        [sys.executable, "-m", "comanip.replay", "--data", str(data), "--trial", meta["id"], "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "Warning" not in r.stderr, r.stderr
    assert str(out) in r.stdout
    assert set(read_rrd(out)) >= SAMPLED_ENTITIES
    bad = tmp_path / "bad.rrd"
    r = subprocess.run(
        [sys.executable, "-m", "comanip.replay", "--data", str(data), "--trial", "nope", "--out", str(bad)],
        capture_output=True, text=True, timeout=120,
    )
    assert r.returncode == 1
    assert "no trial 'nope'" in r.stderr
    assert not bad.exists() and leftovers(tmp_path) == []


def test_replay_after_importing_the_submodule(quick3, tmp_path):
    """`import comanip.replay` rebinds the name to the module: it still replays."""
    import comanip.replay  # noqa: F401

    data, _ = quick3
    _, meta = conflict_trial(data)
    out = comanip.replay(data, meta["id"], out=tmp_path / "m.rrd")
    assert set(read_rrd(out)) >= SAMPLED_ENTITIES


def test_replay_errors(quick3, tmp_path):
    data, _ = quick3
    m = comanip.read_manifest(data)
    tid = m["trials"][0]["id"]
    out = tmp_path / "x.rrd"
    with pytest.raises(comanip.ComanipError, match="no such dataset folder"):
        comanip.replay(tmp_path / "no_data", tid, out=out)
    with pytest.raises(comanip.ComanipError, match="no trial 'nope'.*" + tid):
        comanip.replay(data, "nope", out=out)
    with pytest.raises(comanip.ComanipError, match="no such folder"):
        comanip.replay(data, tid, out=tmp_path / "no_dir" / "x.rrd")
    with pytest.raises(comanip.ComanipError, match=r"\.rrd"):
        comanip.replay(data, tid, out=tmp_path / "x.txt")
    with pytest.raises(comanip.ComanipError, match="no_model.json"):
        comanip.replay(data, tid, out=out, model=tmp_path / "no_model.json")
    assert not out.exists() and leftovers(tmp_path) == []

    # A dataset whose trial has no tray pose (the whole group null, as an
    # import without motion capture of the tray writes it).
    import pyarrow as pa
    import pyarrow.parquet as pq

    notray = tmp_path / "notray"
    shutil.copytree(data, notray)
    f = notray / "trials" / f"{tid}.parquet"
    table = pq.read_table(f)
    for c in ("tray_x", "tray_y", "tray_z", "tray_qw", "tray_qx", "tray_qy", "tray_qz",
              "imu_ax", "imu_ay", "imu_az", "imu_wx", "imu_wy", "imu_wz"):
        i = table.schema.get_field_index(c)
        table = table.set_column(i, table.schema.field(i), pa.nulls(table.num_rows, pa.float64()))
    pq.write_table(table, f)
    # The Rust reader accepts the file (the pose is optional) ...
    assert np.isnan(_core.load_trial(str(notray), tid)["tray_x"]).all()
    # ... the replay refuses it, naming the file and the columns, and an
    # existing output is left as it was.
    out.write_bytes(b"old")
    with pytest.raises(comanip.ComanipError, match=f"{tid}.parquet: the trial has no tray pose.*tray_x"):
        comanip.replay(notray, tid, out=out)
    assert out.read_bytes() == b"old" and leftovers(tmp_path) == []
