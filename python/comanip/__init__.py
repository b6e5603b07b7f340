"""comanip: simulated dyadic tray carrying from Python.

The Rust crates of the comanip workspace (rapier3d simulation, datasets,
the online intent recognizer, the robot partner) behind a small Python API:

* :func:`simulate` / :func:`simulate_trial` - run a study (as ``comanip
  simulate``) into a dataset directory, or one trial into numpy arrays;
* :func:`read_dataset` - a dataset directory as one pandas (or polars)
  frame, the manifest's per-trial fields as columns;
* :class:`OnlineRecognizer` - the streaming recognizer of ``comanip stream``;
  :func:`train_model` trains a model file as ``comanip train`` does;
* :func:`replay` - one trial as a 3-D Rerun recording (``.rrd``; also
  ``python -m comanip.replay``; ``pip install comanip[replay]``);
* ``comanip.gym`` - the Gymnasium environment ``comanip/TrayCarry-v0``
  (the agent is the robot partner's lead velocity).

Every error of the Rust library is raised as :class:`ComanipError` (a
``ValueError``) with the Rust message (file, field, line).
"""

from ._core import ComanipError, __version__, builtin_studies, study_info
from .dataset import (
    FILE_COLUMNS,
    HANDLE_COLUMNS,
    read_dataset,
    read_manifest,
    simulate,
    simulate_trial,
    train_model,
)
from .recognizer import OnlineRecognizer, label_name
from ._replay import replay

__all__ = [
    "ComanipError",
    "FILE_COLUMNS",
    "HANDLE_COLUMNS",
    "OnlineRecognizer",
    "__version__",
    "builtin_studies",
    "label_name",
    "read_dataset",
    "read_manifest",
    "replay",
    "simulate",
    "simulate_trial",
    "study_info",
    "train_model",
]
