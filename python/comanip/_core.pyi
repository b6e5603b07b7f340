"""Type stubs of the Rust extension module ``comanip._core`` (python/src/)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class ComanipError(ValueError):
    """An error of the comanip library, with the Rust message."""

def builtin_studies() -> List[str]: ...
def study_info(study: Optional[str] = None, seed: Optional[int] = None) -> Dict[str, Any]: ...
def simulate(
    out: str,
    study: Optional[str] = None,
    trials: Optional[int] = None,
    seed: Optional[int] = None,
    jobs: Optional[int] = None,
    force: bool = False,
) -> Dict[str, Any]: ...
def simulate_trial(
    study: Optional[str] = None, index: int = 0, seed: Optional[int] = None
) -> Tuple[Dict[str, npt.NDArray[Any]], str]: ...
def read_manifest(dir: str) -> str: ...
def load_trial(dir: str, trial: str) -> Dict[str, npt.NDArray[Any]]: ...
def train_model(
    data: str,
    out: str,
    model: str = "adaboost",
    feature_set: str = "1",
    window: int = 60,
    reduce: str = "auto",
    labels: str = "pipeline",
    seed: int = 0,
    strength_horizon: float = 0.0,
) -> str: ...

class OnlineRecognizer:
    def __init__(self, model: str, goals: Optional[Sequence[Tuple[float, float]]] = None) -> None: ...
    def push(self, sample: npt.NDArray[np.float64]) -> Tuple[str, str]: ...
    def run(self, samples: npt.NDArray[np.float64]) -> npt.NDArray[np.uint8]: ...
    def reset(self) -> None: ...
    @property
    def strength(self) -> Tuple[Optional[str], Optional[str]]: ...
    @property
    def sample_rate_hz(self) -> float: ...
    @property
    def n_goals(self) -> int: ...
    @property
    def model_goals(self) -> List[Tuple[str, float, float]]: ...

class TrayCarryCore:
    def __init__(
        self,
        study: Optional[str] = None,
        partner: Optional[str] = None,
        goal: Optional[int] = None,
        control_hz: float = 50.0,
        max_duration: Optional[float] = None,
        robot_control_hz: float = 200.0,
        w_progress: float = 10.0,
        w_stretch: float = 0.02,
        w_effort: float = 0.002,
        w_goal: float = 10.0,
        w_wrong_goal: float = 5.0,
    ) -> None: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def n_goals_(self) -> int: ...
    @property
    def lead_speed(self) -> float: ...
    @property
    def control_hz(self) -> float: ...
    @property
    def period(self) -> int: ...
    @property
    def max_duration(self) -> float: ...
    @property
    def goals(self) -> List[Tuple[str, float, float]]: ...
    def reset(self, seed: int) -> Tuple[npt.NDArray[np.float32], Dict[str, Any]]: ...
    def step(
        self, ax: float, ay: float
    ) -> Tuple[npt.NDArray[np.float32], float, bool, bool, Dict[str, Any]]: ...

def bench_rust_steps(
    n: int,
    seeds: List[int],
    study: Optional[str] = None,
    partner: Optional[str] = None,
    ax: float = 0.0,
    ay: float = 0.0,
    control_hz: float = 50.0,
) -> List[float]: ...
def predict_offline(model: str, dir: str, trial: str) -> npt.NDArray[np.uint8]: ...

class TrayCarryBatchCore:
    def __init__(self, n: int, **kwargs: Any) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    def reset(
        self, indices: List[int], seeds: List[int]
    ) -> Tuple[npt.NDArray[np.float32], List[Tuple[int, int]]]: ...
    def step(
        self, actions: npt.NDArray[np.float64], active: Optional[List[bool]] = None
    ) -> Tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.int64],
        npt.NDArray[np.float64],
    ]: ...
