import pytest

import comanip

QUICK = "builtin:quick"


@pytest.fixture(scope="session")
def quick3(tmp_path_factory):
    """A 3-trial dataset of the quick study, simulated from Python."""
    out = tmp_path_factory.mktemp("data") / "quick3"
    summary = comanip.simulate(out, study=QUICK, trials=3, seed=2023)
    return out, summary


@pytest.fixture(scope="session")
def model_file(tmp_path_factory):
    """A small recognizer model, trained through the binding on 16 quick trials."""
    root = tmp_path_factory.mktemp("model")
    data = root / "quick16"
    comanip.simulate(data, study=QUICK, trials=16, seed=2023)
    model = root / "model.json"
    line = comanip.train_model(data, model, model="adaboost", window=60, seed=0)
    assert "trained adaboost" in line, line
    return model, data
