"""nhsim from Python: run a scene, sweep a parameter space.

The same scene files (a path, or a shipped scene's name such as ``"ch4_smooth"``) and the same
code as the ``nhsim`` command line::

    import nhsim
    r = nhsim.run("ch4_smooth", set={"controller.alpha": 2.0}, duration=10.0)
    r.columns["x1"]            # NumPy array, sampled at r.columns["t"]
    r.results["cost"]["J"]     # the `nhsim run --json` object as a dict

    table = nhsim.sweep("ch4_smooth", vary={"initial_state.1": "-1:1:5",
                                            "initial_state.2": "normal(1,0.2)"}, runs=20, seed=1)
    table.to_pandas()          # one row per run: the varied values, `error`, the results

See docs/sweep.md for the --vary grammar, the rows and the summary.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _nhsim

__all__ = ["Run", "run", "sweep", "shipped_scenes", "__version__"]
__version__ = _nhsim.__version__


@dataclass
class Run:
    """One simulated scene: its time series and its results."""

    #: Column name -> float64 array, ``"t"`` first, then the run's signals in CSV order.
    columns: Dict[str, np.ndarray] = field(default_factory=dict)
    #: The ``nhsim run --json`` object.
    results: Dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        t = self.columns.get("t")
        return 0 if t is None else len(t)


def _overrides(set: Optional[Mapping[str, Any]], duration: Optional[float]) -> list:
    out = list(_nhsim.overrides(dict(set))) if set else []
    if duration is not None:
        d = float(duration)
        if not (np.isfinite(d) and d > 0):
            raise ValueError(f"duration: expected a positive number of seconds, got {duration}")
        out.append(f"sim.duration={d!r}")
    return out


def _scene(scene: Union[str, os.PathLike]) -> str:
    return os.fspath(scene)


def run(scene: Union[str, os.PathLike], set: Optional[Mapping[str, Any]] = None,
        duration: Optional[float] = None) -> Run:
    """Loads and simulates ``scene`` with ``set`` overrides (``{"controller.alpha": 2.0}``, the
    paths of ``--set``) and an optional horizon in seconds.

    Bad input (an unknown path, a value out of range) raises ``ValueError`` with the message
    the command line prints.
    """
    names, data, n, results = _nhsim.run(_scene(scene), _overrides(set, duration))
    flat = np.frombuffer(data, dtype="<f8")
    columns = {name: flat[k * n:(k + 1) * n].copy() for k, name in enumerate(names)}
    return Run(columns=columns, results=json.loads(results))


_ARROW_TYPES = {"index": "uint64", "number": "float64", "bool": "bool_", "text": "string"}


def _vary_args(vary: Union[Mapping[str, Any], Sequence[str]]) -> list:
    if isinstance(vary, Mapping):
        out = []
        for path, spec in vary.items():
            if isinstance(spec, (list, tuple)):
                spec = _nhsim.toml_value(list(spec))
            out.append(f"{path}={spec}")
        return out
    if isinstance(vary, str):
        return [vary]
    return list(vary)


def sweep(scene: Union[str, os.PathLike], vary: Union[Mapping[str, Any], Sequence[str]],
          runs: Optional[int] = None, seed: int = 0, set: Optional[Mapping[str, Any]] = None,
          duration: Optional[float] = None, shard: Optional[str] = None,
          threads: Optional[int] = None, success: Optional[str] = None,
          out: Optional[Union[str, os.PathLike]] = None, resume: bool = False,
          pandas: bool = False):
    """Runs ``scene`` over a parameter space, as ``nhsim sweep`` does, on all cores.

    ``vary`` maps paths to values: ``"START:STOP:COUNT"``, a list ``[v1, v2]``,
    ``"normal(mu,sigma)"`` or ``"uniform(a,b)"`` (or is a list of ``"PATH=VALUES"`` strings);
    ``runs`` samples of the random values per grid cell, seeded with ``seed`` (the same runs as
    the command line's). Returns a ``pyarrow.Table`` with one row per run (``pandas=True``: a
    ``pandas.DataFrame``). With ``out``, the sweep's directory (``runs.csv``, ``runs.parquet``,
    ``summary.json``, ``sweep.json``) is written as the command line writes it, and the table
    is read from its Parquet file.
    """
    import pyarrow as pa

    sets = _overrides(set, None)
    args = dict(runs=runs, seed=int(seed), set=sets, duration=None if duration is None else float(duration),
                shard=shard, threads=threads, success=success, resume=resume)
    if out is not None:
        import pyarrow.parquet as pq

        _nhsim.sweep(_scene(scene), _vary_args(vary), out=os.fspath(out), **args)
        table = pq.read_table(os.path.join(os.fspath(out), "runs.parquet"))
    else:
        names, types, values = _nhsim.sweep(_scene(scene), _vary_args(vary), **args)
        arrays = [pa.array(v, type=getattr(pa, _ARROW_TYPES[t])()) for v, t in zip(values, types)]
        table = pa.Table.from_arrays(arrays, names=names)
    return table.to_pandas() if pandas else table


def shipped_scenes() -> list:
    """The names of the scenes shipped with nhsim (``"ch4_smooth"``, ...)."""
    return list(_nhsim.shipped_scenes())
