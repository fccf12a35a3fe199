"""Studies: a validated study file with overrides, and the analyses on it.

Every analysis method runs the command line's command of the same name
through the library's application layer (the same validation, the same
messages, the same result files) with the GIL released. Without ``out=``
the run writes into a temporary folder that is read and removed; with
``out=`` the folder is kept, exactly as ``gearchaos COMMAND --out`` writes
it (an existing folder is replaced only when gearchaos wrote it).
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _core
from ._errors import GearchaosError
from ._results import (
    BasinsResult,
    CalibrateResult,
    CertifyResult,
    ContinuationResult,
    FrfResult,
    MapResult,
    OptimiseResult,
    Result,
    RunupResult,
    SimulateResult,
    SweepResult,
    read_folder,
)

PathLike = Union[str, "os.PathLike[str]"]
#: A progress callback: ``progress(done, total, stage)``; True for a tqdm
#: bar, False for none, None for a tqdm bar where tqdm is installed.
ProgressArg = Union[None, bool, Callable[[int, int, str], Any]]
#: A scan axis: ``"rpm:2000:6000:41"`` or ``("rpm", 2000, 6000, 41)``.
Axis = Union[str, Tuple[str, float, float, int]]
Overrides = Union[None, Mapping[str, Any], Iterable[str]]


def _literal(v: Any) -> str:
    """``v`` as the VALUE of a ``--set KEY=VALUE`` override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        # In TOML quotes: a str stays a string ("123", "" included).
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(json.dumps(x) if isinstance(x, str) else _literal(x) for x in v) + "]"
    raise TypeError(f"an override's value is a number, bool, str or list, not {type(v).__name__}")


def _overrides(set: Overrides) -> List[str]:
    """``set`` (a dict of dotted keys, or ``KEY=VALUE`` strings) as ``--set`` words."""
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [f"{k}={_literal(v)}" for k, v in set.items()]
    if isinstance(set, str):
        return [set]
    return [str(s) for s in set]


def _axis(a: Optional[Axis]) -> Optional[str]:
    if a is None or isinstance(a, str):
        return a
    name, lo, hi, n = a
    return f"{name}:{lo!r}:{hi!r}:{int(n)}"


def _pairs(d: Union[None, Mapping[str, float], Sequence[str]]) -> Optional[List[str]]:
    if d is None:
        return None
    if isinstance(d, Mapping):
        return [f"{k}={_literal(v)}" for k, v in d.items()]
    return [str(s) for s in d]


class _Bar:
    """A tqdm bar per stage of a run."""

    def __init__(self) -> None:
        from tqdm.auto import tqdm

        self._tqdm = tqdm
        self._bar: Any = None
        self._stage: Optional[Tuple[str, int]] = None

    def __call__(self, done: int, total: int, stage: str) -> None:
        if self._stage != (stage, total):
            self.close()
            self._bar = self._tqdm(total=total, desc=stage or None, leave=False)
            self._stage = (stage, total)
        self._bar.n = done
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _progress(progress: ProgressArg) -> Any:
    if progress is False:
        return None
    if progress is None or progress is True:
        try:
            return _Bar()
        except ImportError:
            if progress is True:
                raise
            return None
    if not callable(progress):
        raise TypeError("progress is a callable progress(done, total, stage), True, False or None")
    return progress


def execute(
    command: str,
    args: Dict[str, Any],
    *,
    progress: ProgressArg = False,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs a command of the command line with its arguments by id
    (``{"study": "s.toml", "param": "omega", "from": 0.3}``); returns its
    console text and remarks. The building block of every method here."""
    cb = _progress(progress)
    try:
        return _core.execute(command, {k: v for k, v in args.items() if v is not None}, cb, threads)
    finally:
        if isinstance(cb, _Bar):
            cb.close()


# The command line's option ids whose keyword argument here has another
# name (every other id: its dashes as underscores).
_KEYWORDS = {"from": "start", "to": "stop", "start": "init", "no-neighbours": "neighbours"}


def _keyword(cli_id: str) -> str:
    return _KEYWORDS.get(cli_id, cli_id.replace("-", "_"))


def _python_names(message: str) -> str:
    """A message of the command line's in the words of this API: options
    as the keyword arguments the caller wrote, overrides as ``set=``."""
    message = re.sub(
        r"(?:option `--|argument `)([a-z][a-z0-9-]*)`", lambda m: f"argument `{_keyword(m.group(1))}`", message
    )
    return re.sub(r"--set ([A-Za-z_][\w.\[\]-]*)=([^`\s]*)", lambda m: f"set={{{m.group(1)!r}: {m.group(2)}}}", message)


def _renamed(e: BaseException) -> BaseException:
    if e.args and isinstance(e.args[0], str):
        text = _python_names(e.args[0])
        e.args = (text,) + tuple(e.args[1:])
        if hasattr(e, "message"):
            e.message = text  # type: ignore[attr-defined]
    return e


def _run(
    command: str,
    args: Dict[str, Any],
    out: Optional[PathLike],
    progress: ProgressArg,
    threads: Optional[int],
) -> Result:
    """Runs ``command`` into ``out`` (or a temporary folder) and reads it;
    its errors name the keyword arguments of this API."""
    try:
        if out is not None:
            folder = Path(out)
            said = execute(command, {**args, "out": folder}, progress=progress, threads=threads)
            return read_folder(folder, True, said["said"], said["notes"])
        with tempfile.TemporaryDirectory(prefix="gearchaos-") as tmp:
            folder = Path(tmp) / "result"
            said = execute(command, {**args, "out": folder}, progress=progress, threads=threads)
            return read_folder(folder, False, said["said"], said["notes"])
    except (GearchaosError, TypeError) as e:
        raise _renamed(e)


class Study:
    """A study file with overrides, validated as ``gearchaos run`` validates
    it (use :func:`load`).

    Attributes:
        path: the study file.
        overrides: the ``KEY=VALUE`` overrides, in order.
        name: the study's name (its result folders' default name).
        kind: its ``analysis.kind`` (``suite`` for a suite file).
    """

    def __init__(self, path: PathLike, set: Overrides = None) -> None:
        self.path = Path(path)
        self.overrides = _overrides(set)
        try:
            info = _core.load(self.path, self.overrides)
        except GearchaosError as e:
            raise _renamed(e)
        self.name: str = info["name"]
        self.kind: str = info["kind"]

    def __repr__(self) -> str:
        ov = f", set={self.overrides!r}" if self.overrides else ""
        return f"gearchaos.load({str(self.path)!r}{ov})  # {self.kind} study {self.name!r}"

    def with_set(self, set: Overrides) -> "Study":
        """This study with more overrides (later ones win)."""
        return Study(self.path, self.overrides + _overrides(set))

    def _args(self, **kw: Any) -> Dict[str, Any]:
        return {"study": self.path, "set": self.overrides or None, **kw}

    def params(self) -> Dict[str, Any]:
        """The physical and dimensionless parameters (``gearchaos params --json``)."""
        said = execute("params", {**self._args(), "json": True})
        return json.loads(said["said"])

    def run(
        self,
        *,
        pdf: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> Result:
        """What the study declares (``analysis.kind``; a suite runs every
        member), then the design report (``gearchaos run``); ``pdf=True``
        also prints report.pdf (needs Chromium). A suite's members are in
        ``.members``."""
        args = self._args(pdf=pdf, **{"max-memory": max_memory})
        return _run("run", args, out, progress, threads)

    def simulate(
        self,
        omega: Optional[float] = None,
        rpm: Optional[float] = None,
        *,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> SimulateResult:
        """One operating point: ``omega`` (mesh frequency ratio w_h / w_n)
        or ``rpm`` (pinion speed), else the study's. Returns the motion
        class, period, LLE (per tau), Floquet multipliers, dynamic factor,
        time history, Poincaré section and spectrum."""
        args = self._args(omega=omega, rpm=rpm, **{"max-memory": max_memory})
        return _run("simulate", args, out, progress, threads)  # type: ignore[return-value]

    def sweep(
        self,
        param: Optional[str] = None,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        points: Optional[int] = None,
        *,
        spacing: Optional[str] = None,
        direction: Optional[str] = None,
        init: Optional[str] = None,
        shard: Optional[str] = None,
        resume: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> SweepResult:
        """A parameter sweep (bifurcation diagram, LLE and dynamic factor).

        Args:
            param: ``omega``, ``rpm``, ``damping``, ``backlash`` (half, mm),
                ``total_backlash`` (µm) or a dotted study key.
            start, stop: first and last value, in the parameter's unit.
            points: number of values.
            spacing: ``"lin"`` or ``"log"``.
            direction: ``"up"``, ``"down"`` or ``"both"``.
            init: each point starts ``"continue"`` (from the previous
                point: a run-up) or ``"fresh"`` (the command line's ``--start``).
            shard: ``"K/N"``, compute only shard K of N.
            resume: take the points an interrupted run journalled.
        Unset arguments come from the study's ``[sweep]``.
        """
        args = self._args(
            param=param, points=points, spacing=spacing, direction=direction,
            start=init, shard=shard, resume=resume, **{"from": start, "to": stop, "max-memory": max_memory},
        )
        return _run("sweep", args, out, progress, threads)  # type: ignore[return-value]

    def map(
        self,
        x: Optional[Axis] = None,
        y: Optional[Axis] = None,
        z: Optional[Axis] = None,
        *,
        init: Optional[str] = None,
        shard: Optional[str] = None,
        resume: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> MapResult:
        """A 2-D stability map over axes ``x`` and ``y`` (``z``: a third, one
        slice per value), each ``"name:from:to:points"`` or a tuple
        ``(name, from, to, points)``; ``init`` is ``"fresh"`` or
        ``"continue"`` (each row a run-up along x)."""
        args = self._args(
            x=_axis(x), y=_axis(y), z=_axis(z), start=init, shard=shard, resume=resume,
            **{"max-memory": max_memory},
        )
        return _run("map", args, out, progress, threads)  # type: ignore[return-value]

    def continue_(
        self,
        param: Optional[str] = None,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        *,
        starts: Optional[Sequence[float]] = None,
        period: Optional[int] = None,
        max_steps: Optional[int] = None,
        depth: Optional[int] = None,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> ContinuationResult:
        """Numerical continuation of periodic orbits over ``param`` from
        ``start`` to ``stop``, with their stability and located bifurcations
        (``starts``: values where branches start; ``period``: of the orbits
        started, in mesh periods; ``depth``: period doublings followed)."""
        args = self._args(
            param=param, starts=starts, period=period, depth=depth,
            **{"from": start, "to": stop, "max-steps": max_steps, "max-memory": max_memory},
        )
        return _run("continue", args, out, progress, threads)  # type: ignore[return-value]

    def basins(
        self,
        omega: Optional[float] = None,
        rpm: Optional[float] = None,
        *,
        starts: Optional[int] = None,
        seed: Optional[int] = None,
        neighbours: bool = True,
        x: Optional[Axis] = None,
        y: Optional[Axis] = None,
        max_dynamic_factor: Optional[float] = None,
        shard: Optional[str] = None,
        resume: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> BasinsResult:
        """Coexisting attractors at one speed (or a scan over ``x``/``y``):
        ``starts`` seeded random starts (``seed``), plus continuation starts
        from the neighbouring speeds unless ``neighbours=False``."""
        args = self._args(
            omega=omega, rpm=rpm, starts=starts, seed=seed, x=_axis(x), y=_axis(y), shard=shard,
            resume=resume,
            **{"no-neighbours": not neighbours, "max-dynamic-factor": max_dynamic_factor, "max-memory": max_memory},
        )
        return _run("basins", args, out, progress, threads)  # type: ignore[return-value]

    def optimise(
        self,
        *,
        budget: Optional[int] = None,
        seed: Optional[int] = None,
        resume: bool = False,
        search_only: bool = False,
        from_search: Optional[PathLike] = None,
        shard: Optional[str] = None,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> OptimiseResult:
        """The design search of the study's ``[optimise]`` (plain or robust):
        ``budget`` distinct design evaluations, ``seed`` of the search."""
        args = self._args(
            budget=budget, seed=seed, resume=resume, shard=shard,
            **{"search-only": search_only, "from-search": from_search, "max-memory": max_memory},
        )
        return _run("optimise", args, out, progress, threads)  # type: ignore[return-value]

    def certify(
        self,
        *,
        design: Union[None, Mapping[str, float], Sequence[str]] = None,
        width: Union[None, Mapping[str, float], Sequence[str]] = None,
        factor: Optional[float] = None,
        shard: Optional[str] = None,
        resume: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> CertifyResult:
        """Certifies a design band of a robust study: ``design`` (band
        centres, ``{name: value}`` in the key's unit) and ``width`` (band
        widths); ``factor`` multiplies the speeds and uncertain samples."""
        args = self._args(
            design=_pairs(design), width=_pairs(width), factor=factor, shard=shard, resume=resume,
            **{"max-memory": max_memory},
        )
        return _run("certify", args, out, progress, threads)  # type: ignore[return-value]

    def calibrate(
        self,
        *,
        budget: Optional[int] = None,
        seed: Optional[int] = None,
        resume: bool = False,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> CalibrateResult:
        """Fits the unknowns of the study's ``[calibrate]`` to its
        observations (``budget`` distinct evaluations, ``seed`` of the
        search); ``.fitted``, ``.unknowns`` (with ``identified``) and, with
        ``out=``, ``.calibrated_study``."""
        args = self._args(budget=budget, seed=seed, resume=resume, **{"max-memory": max_memory})
        return _run("calibrate", args, out, progress, threads)  # type: ignore[return-value]

    def runup(
        self,
        from_rpm: Optional[float] = None,
        to_rpm: Optional[float] = None,
        time_s: Optional[float] = None,
        *,
        back: bool = False,
        times_s: Optional[Sequence[float]] = None,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> RunupResult:
        """A transient run-up from ``from_rpm`` to ``to_rpm`` in ``time_s``
        seconds (``back``: then down again; ``times_s``: a family of ramp
        times, s), with its Campbell diagram."""
        args = self._args(
            back=back, **{"from-rpm": from_rpm, "to-rpm": to_rpm, "time-s": time_s, "times-s": times_s,
                          "max-memory": max_memory},
        )
        return _run("runup", args, out, progress, threads)  # type: ignore[return-value]

    def frf(
        self,
        param: Optional[str] = None,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        points: Optional[int] = None,
        *,
        harmonics: Optional[int] = None,
        out: Optional[PathLike] = None,
        max_memory: Union[None, str, float] = None,
        progress: ProgressArg = None,
        threads: Optional[int] = None,
    ) -> FrfResult:
        """The frequency response by harmonic balance over speed (``param``
        ``"omega"`` or ``"rpm"``), ``harmonics`` kept in the balance."""
        args = self._args(
            param=param, points=points, harmonics=harmonics,
            **{"from": start, "to": stop, "max-memory": max_memory},
        )
        return _run("frf", args, out, progress, threads)  # type: ignore[return-value]


def load(path: PathLike, set: Overrides = None) -> Study:
    """The study file ``path`` with overrides ``set`` (a dict of dotted keys,
    ``{"mesh.damping_ratio": 0.05}``, or ``KEY=VALUE`` strings), validated
    as the command line validates it. Raises :class:`StudyError` (with
    ``.file``, ``.line``, ``.key``, ``.range``) for bad input."""
    return Study(path, set)


def report(dir: PathLike, *, pdf: bool = False) -> Path:
    """Writes report.html and report.md (and report.pdf with ``pdf=True``,
    which needs Chromium) from the results in ``dir``; returns report.html."""
    execute("report", {"dir": Path(dir), "pdf": pdf})
    return Path(dir) / "report.html"
