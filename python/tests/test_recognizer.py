import numpy as np
import pytest

import comanip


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


def test_recognizer_labels_track_the_truth(model_file):
    """Over the training trials, the voted intent agrees with the truth well above chance."""
    model, data = model_file
    rec = comanip.OnlineRecognizer(model)
    df = comanip.read_dataset(data)
    agree = total = 0
    for _, trial in df.groupby("trial", sort=False):
        rec.reset()
        codes = rec.run(trial)
        for k in (1, 2):
            truth = trial[f"truth_intent{k}"].to_numpy()
            moving = truth > 0
            agree += int((codes[moving, k - 1] == truth[moving]).sum())
            total += int(moving.sum())
    assert total > 0
    n_goals = rec.n_goals
    assert agree / total > 1.0 / n_goals + 0.1, agree / total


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
