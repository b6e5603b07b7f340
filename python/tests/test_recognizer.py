import numpy as np
import pytest

import comanip
from comanip import _core


def test_online_recognizer_on_arrays(model_file):
    model, data = model_file
    rec = comanip.OnlineRecognizer(model)
    assert rec.sample_rate_hz == 200.0
    n_goals = rec.n_goals
    df = comanip.read_dataset(data)
    trial = df[df["trial"] == df["trial"].iloc[0]]
    codes = rec.run(trial)
    assert codes.shape == (len(trial), 2) and codes.dtype == np.uint8
    assert codes.max() <= n_goals
    # Sample by sample gives the same labels as the batch call.
    rec.reset()
    x = trial[comanip.HANDLE_COLUMNS].to_numpy()
    pushed = [rec.push(row) for row in x]
    names1, names2 = zip(*pushed)
    assert list(names1) == [comanip.label_name(c) for c in codes[:, 0]]
    assert list(names2) == [comanip.label_name(c) for c in codes[:, 1]]
    # A partner with a goal is recognized as going somewhere.
    assert (codes[:, 0] > 0).any() or (codes[:, 1] > 0).any()


def test_online_equals_the_rust_offline_path(model_file):
    """OnlineRecognizer.run on pyarrow-read rows equals the recognizer crate's
    offline predict_stream + vote on the Rust-loaded recording (the sample
    layout, goals and voting of the binding are the crate's)."""
    model, data = model_file
    rec = comanip.OnlineRecognizer(model)
    df = comanip.read_dataset(data)
    ids = list(dict.fromkeys(df["trial"]))
    nonidle = 0
    for t in ids[:6]:
        rec.reset()
        online = rec.run(df[df["trial"] == t])
        offline = _core.predict_offline(str(model), str(data), t)
        np.testing.assert_array_equal(online, offline, err_msg=t)
        nonidle += int((online > 0).sum())
    assert nonidle > 0


def test_recognizer_errors(tmp_path, model_file):
    model, _ = model_file
    with pytest.raises(comanip.ComanipError, match="no_model.json"):
        comanip.OnlineRecognizer(tmp_path / "no_model.json")
    bad = tmp_path / "bad_model.json"
    bad.write_text('{"format": "nope"}')
    with pytest.raises(comanip.ComanipError, match="bad_model.json"):
        comanip.OnlineRecognizer(bad)
    with pytest.raises(comanip.ComanipError, match="goals"):
        comanip.OnlineRecognizer(model, goals=[(1.0, 0.0)] * 7)
    rec = comanip.OnlineRecognizer(model)
    with pytest.raises(comanip.ComanipError, match="18"):
        rec.push(np.zeros(5))
    with pytest.raises(comanip.ComanipError, match="f1_y"):
        rec.push(np.array([0.0, np.inf] + [0.0] * 16))
    with pytest.raises(comanip.ComanipError, match="shape"):
        rec.run(np.zeros((4, 3)))
    with pytest.raises(comanip.ComanipError, match="model="):
        comanip.train_model(tmp_path, tmp_path / "m.json", model="deepnet")
