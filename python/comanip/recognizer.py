"""The online intent recognizer (``comanip stream``'s streaming code)."""

from __future__ import annotations

import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import ComanipError
from .dataset import HANDLE_COLUMNS

PathLike = Union[str, "os.PathLike[str]"]


def label_name(code: int) -> str:
    """The name of a label code: ``0`` is ``idle``, ``i`` is goal ``g<i>``."""
    code = int(code)
    if code < 0 or code > 255:
        raise ComanipError(f"label code {code}: expected 0 ..= 255")
    return "idle" if code == 0 else f"g{code}"


def _as_matrix(samples: Any) -> np.ndarray:
    """``(n, 18)`` float64 from an array or a frame / mapping with the handle columns."""
    if isinstance(samples, np.ndarray):
        a = samples
    elif hasattr(samples, "columns") or isinstance(samples, Mapping):
        cols = list(samples.columns) if hasattr(samples, "columns") else list(samples.keys())
        missing = [c for c in HANDLE_COLUMNS if c not in cols]
        if missing:
            raise ComanipError(
                f"samples: no column `{missing[0]}`; expected the handle columns {HANDLE_COLUMNS}"
            )
        a = np.column_stack([np.asarray(samples[c], dtype=np.float64) for c in HANDLE_COLUMNS])
    else:
        a = np.asarray(samples, dtype=np.float64)
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != len(HANDLE_COLUMNS):
        raise ComanipError(
            f"samples: shape {a.shape}, expected (n, {len(HANDLE_COLUMNS)}) "
            f"(columns {' '.join(HANDLE_COLUMNS)})"
        )
    return np.ascontiguousarray(a)


class OnlineRecognizer:
    """Streaming intent recognizer over a model file of ``comanip train``.

    ``push`` one sample of both handles (18 values: partner 1's force,
    position, velocity, then partner 2's; x y z each; world frame; at the
    model's sample rate) and get each partner's voted intent; ``run`` a
    whole array (or a frame with the columns ``f1_x`` ... ``v2_z``, e.g. one
    trial of :func:`comanip.read_dataset`). ``goals``: ``(x, y)`` positions
    of the environment's goals (default: the training goals in the model).
    """

    def __init__(self, model: PathLike, goals: Optional[Sequence[Tuple[float, float]]] = None):
        g = None if goals is None else [(float(x), float(y)) for x, y in goals]
        self._rec = _core.OnlineRecognizer(os.fspath(model), g)

    def push(self, sample: Any) -> Tuple[str, str]:
        """Feeds one sample; returns the voted intents ``(partner1, partner2)`` (``idle``, ``g1``, ...)."""
        if isinstance(sample, Mapping):
            v = np.array([float(sample[c]) for c in HANDLE_COLUMNS])
        else:
            v = np.ascontiguousarray(np.asarray(sample, dtype=np.float64).reshape(-1))
        return self._rec.push(v)

    def run(self, samples: Any, names: bool = False) -> Any:
        """Feeds every sample in order; returns the voted label codes, shape ``(n, 2)`` uint8.

        With ``names=True``, two lists of label names (partner 1, partner 2).
        """
        codes = self._rec.run(_as_matrix(samples))
        if names:
            return [label_name(c) for c in codes[:, 0]], [label_name(c) for c in codes[:, 1]]
        return codes

    def reset(self) -> None:
        """Forgets every sample seen (a new trial)."""
        self._rec.reset()

    @property
    def strength(self) -> Tuple[Optional[str], Optional[str]]:
        """Each partner's recognized intent strength (``hard``/``soft``), ``None`` while unknown."""
        return self._rec.strength

    @property
    def sample_rate_hz(self) -> float:
        """The sample rate the model was trained at, Hz."""
        return self._rec.sample_rate_hz

    @property
    def n_goals(self) -> int:
        """The number of goals."""
        return self._rec.n_goals

    @property
    def model_goals(self) -> list:
        """The training goals stored in the model, ``(name, x, y)``."""
        return self._rec.model_goals

    def __repr__(self) -> str:
        return repr(self._rec)
