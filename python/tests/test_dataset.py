import json

import numpy as np
import pytest

import comanip
from comanip import _core

from conftest import QUICK


def test_round_trip_matches_manifest_and_rust_reader(quick3):
    out, summary = quick3
    assert summary["trials"] == 3
    manifest = json.loads((out / "manifest.json").read_text())
    ids = [t["id"] for t in manifest["trials"]]
    assert len(ids) == 3
    # The Rust reader opens it and agrees with the file.
    assert comanip.read_manifest(out) == manifest

    df = comanip.read_dataset(out)
    assert list(df.columns[: len(comanip.FILE_COLUMNS)]) == comanip.FILE_COLUMNS
    assert list(df.columns[len(comanip.FILE_COLUMNS) :]) == comanip.dataset.MANIFEST_COLUMNS
    # Trial ids in manifest order, sample counts as the manifest says.
    assert list(dict.fromkeys(df["trial"])) == ids
    counts = df.groupby("trial", sort=False).size()
    for t in manifest["trials"]:
        assert counts[t["id"]] == t["n_samples"]
        rows = df[df["trial"] == t["id"]]
        assert (rows["dyad"] == t["dyad"]).all()
        assert (rows["beep_time"] == t["beep_time"]).all()
        assert (rows["partner1_importance"] == t["partners"][0]["importance"]).all()
        assert (rows["timed_out"] == t["outcome"]["timed_out"]).all()
    assert len(df) == sum(t["n_samples"] for t in manifest["trials"])

    # Every signal column equals what the Rust reader loads.
    for t in ids:
        rust = _core.load_trial(str(out), t)
        rows = df[df["trial"] == t]
        assert set(rust) == set(comanip.FILE_COLUMNS) - {"trial"}
        for c, v in rust.items():
            np.testing.assert_array_equal(rows[c].to_numpy(), v, err_msg=f"{t} {c}")


def test_polars_and_arrow_backends(quick3):
    out, _ = quick3
    pdf = comanip.read_dataset(out)
    pl = comanip.read_dataset(out, backend="polars")
    assert pl.shape == pdf.shape
    assert pl.columns == list(pdf.columns)
    np.testing.assert_array_equal(pl["f1_x"].to_numpy(), pdf["f1_x"].to_numpy())
    tab = comanip.read_dataset(out, backend="arrow", columns=["t", "f2_y", "n_samples"])
    assert tab.column_names == ["trial", "t", "f2_y", "n_samples"]
    assert tab.num_rows == len(pdf)


def test_simulate_trial_equals_the_dataset_run(quick3):
    out, _ = quick3
    df = comanip.read_dataset(out)
    manifest = comanip.read_manifest(out)
    cols, meta = comanip.simulate_trial(study=QUICK, index=1, seed=2023, with_meta=True)
    assert meta == manifest["trials"][1]
    rows = df[df["trial"] == meta["id"]]
    assert len(cols["t"]) == meta["n_samples"] == len(rows)
    for c, v in cols.items():
        np.testing.assert_array_equal(rows[c].to_numpy(), v, err_msg=c)
    # Another seed is another trial.
    other = comanip.simulate_trial(study=QUICK, index=1, seed=7)
    assert not np.array_equal(other["f1_x"][:100], cols["f1_x"][:100])


def test_bad_study_path_names_the_file(tmp_path):
    missing = tmp_path / "no_such_study.toml"
    with pytest.raises(comanip.ComanipError, match="no_such_study.toml"):
        comanip.simulate(tmp_path / "out", study=missing, trials=1)
    assert issubclass(comanip.ComanipError, ValueError)


def test_bad_study_field_names_file_line_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "builtin:quick"\ninteractions = -3\n')
    with pytest.raises(comanip.ComanipError) as e:
        comanip.simulate_trial(study=bad)
    msg = str(e.value)
    assert "bad.toml" in msg and "interactions" in msg, msg
    bad.write_text("name = [unclosed\n")
    with pytest.raises(comanip.ComanipError, match=r"bad\.toml:1"):
        comanip.simulate_trial(study=bad)


def test_other_bad_input(tmp_path, quick3):
    out, _ = quick3
    with pytest.raises(comanip.ComanipError, match="builtin:quick"):
        comanip.simulate_trial(study="builtin:nope")
    with pytest.raises(comanip.ComanipError, match="index=150"):
        comanip.simulate_trial(study=QUICK, index=150)
    with pytest.raises(comanip.ComanipError, match="trials=0"):
        comanip.simulate(tmp_path / "x", study=QUICK, trials=0)
    with pytest.raises(comanip.ComanipError, match="seed"):
        comanip.simulate_trial(study=QUICK, seed=-1)
    # An existing dataset is not replaced without force.
    with pytest.raises(comanip.ComanipError):
        comanip.simulate(out, study=QUICK, trials=1)
    with pytest.raises(comanip.ComanipError, match="nothing_here: no such dataset folder"):
        comanip.read_dataset(tmp_path / "nothing_here")
    (tmp_path / "empty").mkdir()
    with pytest.raises(comanip.ComanipError, match="manifest.json"):
        comanip.read_dataset(tmp_path / "empty")
    with pytest.raises(comanip.ComanipError, match="backend"):
        comanip.read_dataset(out, backend="excel")


def test_simulate_is_deterministic_for_any_jobs(tmp_path):
    a = tmp_path / "a"
    b = tmp_path / "b"
    c = tmp_path / "c"
    comanip.simulate(a, study=QUICK, trials=2, seed=5, jobs=1)
    comanip.simulate(b, study=QUICK, trials=2, seed=5, jobs=2)
    comanip.simulate(c, study=QUICK, trials=2, seed=6, jobs=2)
    files = sorted(p.name for p in (a / "trials").iterdir())
    assert len(files) == 2
    for f in files:
        assert (a / "trials" / f).read_bytes() == (b / "trials" / f).read_bytes()
    assert (a / "manifest.json").read_bytes() == (b / "manifest.json").read_bytes()
    assert comanip.read_manifest(a)["seed"] == 5
    assert (a / "trials" / files[0]).read_bytes() != (c / "trials" / files[0]).read_bytes()


def test_study_info_and_builtins():
    names = comanip.builtin_studies()
    assert "builtin:icmi23" in names and "builtin:quick" in names
    info = comanip.study_info(QUICK)
    assert info["interactions"] == 150 and info["seed"] == 2023
    assert [g[0] for g in info["goals"]] == ["g1", "g2", "g3"]
    assert comanip.study_info()["name"] == "icmi23"
    assert comanip.study_info(QUICK, seed=9)["seed"] == 9
