"""flapfsi: flapping-wing flight with fluid-structure interaction, from Python.

The same builder and case files as the C++ SDK:

    import flapfsi
    case = flapfsi.load_case("examples/cases/hawkmoth_forward.toml",
                             overrides={"flyer.wing_mass_ratio": 0.0})
    result = flapfsi.run(case, output_dir="out/massless")
    result.history["u_mps"]          # numpy arrays, columns as in history.csv

Submodules mirror the C++ libraries: kinematics, dynamics, aero, sim.
Errors are flapfsi.Error subclasses that are also ValueError, KeyError,
TypeError, OSError or ArithmeticError, with the C++ message.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Mapping, Optional, Union

import numpy as np

from . import _core
from ._core import (  # noqa: F401  (re-exported)
    CaseFileError,
    CaseTypeError,
    ConfigError,
    DimensionError,
    Error,
    NotAvailable,
    NumericalError,
    UnknownKeyError,
    aero,
    dynamics,
    kinematics,
    sim,
)

__version__: str = _core.version()

__all__ = [
    "__version__", "Error", "ConfigError", "DimensionError", "NumericalError", "NotAvailable",
    "UnknownKeyError", "CaseTypeError", "CaseFileError", "Result", "load_case", "parse_case",
    "run", "kinematics", "dynamics", "aero", "sim", "deg",
]


def deg(x: float) -> float:
    """Degrees to radians (the C++ API takes radians)."""
    return math.radians(x)


def _toml_value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, np.integer, np.floating)):
        v = float(value) if isinstance(value, (float, np.floating)) else int(value)
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(f"--set: key '{key}': expected a finite number, got {v}")
        return repr(v)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise CaseTypeError(
        f"overrides: key '{key}': expected a number, a bool or a string, got {type(value).__name__}")


def _overrides(overrides: Optional[Mapping[str, Any]]):
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise CaseTypeError(f"overrides must be a dict of 'section.key': value, got {type(overrides).__name__}")
    return [(str(k), _toml_value(str(k), v)) for k, v in overrides.items()]


def load_case(path: Union[str, os.PathLike], overrides: Optional[Mapping[str, Any]] = None) -> "sim.CaseConfig":
    """Load a TOML case file; `overrides` maps 'section.key' to values (as --set)."""
    return _core.sim.load_case(os.fspath(path), _overrides(overrides))


def parse_case(text: str, source: str = "<string>", overrides: Optional[Mapping[str, Any]] = None) -> "sim.CaseConfig":
    """Parse a case from TOML text."""
    return _core.sim.parse_case(text, source, _overrides(overrides))


@dataclass
class Result:
    """What a run returns: columns of history.csv and wingtips.csv as numpy
    arrays (full precision), and the summary."""

    history: Dict[str, np.ndarray]
    wingtips: Dict[str, np.ndarray]
    summary: Dict[str, Any]
    output_dir: Optional[str] = None
    case_toml: str = field(default="", repr=False)
    #: flow cases: columns of forces.csv (with a body); history is flow_history.csv there
    forces: Dict[str, np.ndarray] = field(default_factory=dict)


def _csv_columns(path: str) -> Dict[str, np.ndarray]:
    if not os.path.exists(path):
        return {}
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    if data.size == 0:
        return {}
    data = np.atleast_1d(data)
    return {name: np.asarray(data[name]) for name in data.dtype.names}


def run(case: Union["sim.CaseConfig", str, os.PathLike],
        overrides: Optional[Mapping[str, Any]] = None,
        output_dir: Optional[Union[str, os.PathLike]] = None,
        progress: Optional[Callable[[float], Any]] = None,
        progress_interval_steps: int = 50) -> Result:
    """Build the simulation a case describes and run it.

    `case` is a CaseConfig or a path. With `output_dir` the same files as the
    flapfsi command are written (byte for byte). A flow case ([flow] enabled =
    true) needs `output_dir`; its Result holds flow_history.csv as `history`
    and forces.csv as `forces`. `progress(fraction)` is called
    every `progress_interval_steps`. Ctrl-C raises KeyboardInterrupt at a step
    boundary; with `output_dir` the folder then holds complete rows and
    status "interrupted" in summary.json.
    """
    if not isinstance(case, _core.sim.CaseConfig):
        case = load_case(case, overrides)
    elif overrides:
        case = parse_case(case.to_toml(), "<case>", overrides)
    if case.is_flow:
        if output_dir is None:
            raise ConfigError("run: a flow case ([flow] enabled = true) writes its fields and histories "
                              "to a folder; pass output_dir")
        out = os.fspath(output_dir)
        summary = _core.sim.run_flow_case(case, out, progress)
        return Result(history=_csv_columns(os.path.join(out, "flow_history.csv")), wingtips={},
                      summary=dict(summary), output_dir=out, case_toml=case.to_toml(),
                      forces=_csv_columns(os.path.join(out, "forces.csv")))
    simulation = _core.sim.Simulation.from_case(case)
    out = None if output_dir is None else os.fspath(output_dir)
    r = simulation.run(progress=progress, progress_interval_steps=progress_interval_steps,
                       output_dir=out, case=case if out is not None else None)
    return Result(history=dict(r["history"]), wingtips=dict(r["wingtips"]), summary=dict(r["summary"]),
                  output_dir=out, case_toml=case.to_toml())
