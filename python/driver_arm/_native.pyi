"""Types of the extension module (python/src, PyO3). Every default marked ``...``
is the ``driver-arm`` command's own default (``driver-arm COMMAND --help``)."""

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
COORDINATES: list[str]
MUSCLES: list[str]

ArrayLike = npt.ArrayLike
Columns = dict[str, npt.NDArray[np.float64]]

class InputError(ValueError): ...
class ComputationError(RuntimeError): ...
class OutputError(OSError): ...
class DriverArmWarning(UserWarning): ...

class Params:
    """The arm's parameters (spec §2), validated whenever made."""

    NAMES: list[str]
    def __init__(self, **values: Union[float, Sequence[float]]) -> None: ...
    @staticmethod
    def from_json(text: str, source: str = "<json>") -> Params: ...
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Params: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Union[float, list[float]]]: ...
    def replace(self, **changes: Union[float, Sequence[float]]) -> Params: ...
    def __getitem__(self, name: str) -> Union[float, list[float]]: ...
    def __getattr__(self, name: str) -> Union[float, list[float]]: ...
    def __eq__(self, other: object) -> bool: ...

class Arm:
    """One parameter set's kernels, posture and statics."""

    reaction_joints: list[str]
    def __init__(self, params: Optional[Params] = None) -> None: ...
    @property
    def params(self) -> Params: ...
    def posture(self, swa_deg: float) -> npt.NDArray[np.float64]: ...
    def statics(self, swa_deg: float) -> dict[str, Any]: ...
    def evaluate(
        self,
        q: ArrayLike,
        qdot: Optional[ArrayLike] = None,
        theta: float = 0.0,
        theta_dot: float = 0.0,
        keys: Optional[Sequence[str]] = None,
    ) -> dict[str, npt.NDArray[np.float64]]: ...
    def evaluate_batch(
        self,
        q: ArrayLike,
        theta: ArrayLike,
        qdot: Optional[ArrayLike] = None,
        theta_dot: Optional[ArrayLike] = None,
        keys: Optional[Sequence[str]] = None,
        out: Optional[dict[str, npt.NDArray[np.float64]]] = None,
    ) -> dict[str, npt.NDArray[np.float64]]: ...

def sweep(
    from_deg: Optional[float] = ...,
    to_deg: Optional[float] = ...,
    step: Optional[float] = ...,
    alpha1: Optional[float] = ...,
    alpha4: Optional[float] = ...,
    params: Optional[Params] = None,
) -> Columns: ...
def stiffness(
    from_deg: Optional[float] = ...,
    to_deg: Optional[float] = ...,
    step: Optional[float] = ...,
    joints: Optional[str] = ...,
    stiffness: Optional[Sequence[float]] = ...,
    damping: Optional[Sequence[float]] = ...,
    j_str: Optional[float] = ...,
    b_str: Optional[float] = ...,
    preload: Optional[str] = ...,
    cocontraction: Optional[float] = ...,
    exponent: Optional[float] = ...,
    abduction: bool = False,
    tendon: bool = False,
    params: Optional[Params] = None,
) -> Columns: ...
def population(
    n: Optional[int] = ...,
    seed: Optional[int] = ...,
    vary: Optional[Sequence[str]] = ...,
    women: Optional[float] = ...,
    from_deg: Optional[float] = ...,
    to_deg: Optional[float] = ...,
    step: Optional[float] = ...,
    percentiles: Optional[Sequence[float]] = ...,
    bins: Optional[int] = ...,
    threads: Optional[int] = ...,
    alpha1: Optional[float] = ...,
    alpha4: Optional[float] = ...,
    stiffness: Optional[Sequence[float]] = ...,
    damping: Optional[Sequence[float]] = ...,
    j_str: Optional[float] = ...,
    b_str: Optional[float] = ...,
    preload: Optional[str] = ...,
) -> Columns: ...
def rig(
    swa: Optional[float] = ...,
    amplitude: Optional[float] = ...,
    f_start: Optional[float] = ...,
    f_end: Optional[float] = ...,
    duration: Optional[float] = ...,
    dt: Optional[float] = ...,
    method: Optional[str] = ...,
    stiffness: Optional[Sequence[float]] = ...,
    damping: Optional[Sequence[float]] = ...,
    j_str: Optional[float] = ...,
    b_str: Optional[float] = ...,
    preload: Optional[str] = ...,
    alpha1: Optional[float] = ...,
    alpha4: Optional[float] = ...,
    params: Optional[Params] = None,
    order: Optional[int] = ...,
) -> Columns: ...
def manoeuvre(
    amplitude: Optional[float] = ...,
    frequency: Optional[float] = ...,
    duration: Optional[float] = ...,
    dt: Optional[float] = ...,
    alpha1: Optional[float] = ...,
    alpha4: Optional[float] = ...,
    params: Optional[Params] = None,
) -> Columns: ...
def muscles(
    from_deg: Optional[float] = ...,
    to_deg: Optional[float] = ...,
    step: Optional[float] = ...,
    swa: Optional[float] = None,
    cocontraction: Optional[float] = ...,
    exponent: Optional[float] = ...,
    abduction: bool = False,
    tendon: bool = False,
    alpha1: Optional[float] = ...,
    alpha4: Optional[float] = ...,
    params: Optional[Params] = None,
) -> Union[Columns, dict[str, Any]]: ...
def frf(
    logs: Sequence[Union[str, PathLike[str], Mapping[str, ArrayLike]]],
    time: Optional[str] = ...,
    torque: Optional[str] = ...,
    angle: Optional[str] = ...,
    velocity: Optional[str] = ...,
    segment: Optional[int] = ...,
    overlap: Optional[float] = ...,
    no_pad: bool = False,
    coherence: Optional[float] = ...,
    band: Optional[Sequence[float]] = ...,
    pooled: bool = False,
    j_str: Optional[float] = ...,
    b_str: Optional[float] = ...,
) -> list[dict[str, Any]]: ...
