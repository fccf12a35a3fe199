"""Results: a result folder of the command line, read into Python.

Every run writes the same result folder the command line writes (its
CSV tables, JSON summaries and figures); a result object holds what the
folder holds: ``tables`` (every CSV file, by stem, with the file's
columns), ``data`` (every JSON file, by stem) and, for a folder that is
kept (``out=``), the figures' paths. Each kind adds typed attributes for
what a user asks first (the motion class of a point, the points of a
sweep, ...). :func:`read_results` reads a folder the command line wrote.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, List, Optional, Type, Union

import numpy as np

from ._tables import Table, as_frame, read_table

MARKER = ".gearchaos-result.json"


class Result:
    """A result set of one run (or a suite member).

    Attributes:
        kind: the analysis kind that wrote it (``simulate``, ``sweep``, ...).
        out: the result folder, or None when the run wrote into a temporary
            folder that is gone (everything was read before).
        tables: every CSV file, by stem (``points``), as a DataFrame where
            pandas is installed, else a :class:`Table`.
        data: every JSON file, by stem (``summary``), parsed.
        figures: the figures (SVG and PNG paths, by stem) of a kept folder.
        members: the result sets of a suite's members, by folder name.
        report: report.html of a kept folder that has one (``study.run``).
        console: the run's console text (as the command line prints it).
        notes: the run's remarks (the command line's stderr lines).
    """

    kind: str

    def __init__(self, folder: Path, kind: str, kept: bool, console: str = "", notes: Optional[List[str]] = None) -> None:
        self.kind = kind
        self.out: Optional[Path] = folder if kept else None
        self.console = console
        self.notes = list(notes or [])
        self._tables: Dict[str, Table] = {
            p.stem: read_table(p) for p in sorted(folder.glob("*.csv")) if not p.name.startswith(".")
        }
        self.data: Dict[str, Any] = {}
        for p in sorted(folder.glob("*.json")):
            if p.name.startswith("."):
                continue  # the result marker and the tool's own records
            with open(p, encoding="utf-8") as f:
                self.data[p.stem] = json.load(f)
        self.figures: Dict[str, Dict[str, Path]] = {}
        if kept:
            for p in sorted(folder.iterdir()):
                if p.suffix in (".svg", ".png") and not p.name.startswith("."):
                    self.figures.setdefault(p.stem, {})[p.suffix[1:]] = p
        #: The design report of a kept folder (``run``, ``gc.report``), if written.
        self.report: Optional[Path] = folder / "report.html" if kept and (folder / "report.html").is_file() else None
        self.members: Dict[str, "Result"] = {}
        for sub in sorted(folder.iterdir()):
            if sub.is_dir() and (sub / MARKER).is_file():
                self.members[sub.name] = read_folder(sub, kept)

    @property
    def tables(self) -> Dict[str, Any]:
        """Every CSV table, by stem (DataFrames where pandas is installed)."""
        return {k: as_frame(v) for k, v in self._tables.items()}

    def table(self, name: str) -> Any:
        """The table of ``name.csv`` (DataFrame where pandas is installed)."""
        try:
            return as_frame(self._tables[name])
        except KeyError:
            have = ", ".join(self._tables) or "none"
            raise KeyError(f"this {self.kind} result has no table {name!r}; it has: {have}") from None

    def _has(self, name: str) -> Optional[Any]:
        return self.table(name) if name in self._tables else None

    @property
    def summary(self) -> Dict[str, Any]:
        """The run's summary JSON (``summary.json``, else its kind's own)."""
        for stem in ("summary", self.kind, "best", "robust", "certify", "basins", "runup", "frf", "calibration"):
            if stem in self.data:
                return self.data[stem]
        return {}

    @property
    def parameters(self) -> Dict[str, Any]:
        """The physical and dimensionless parameters the run used."""
        return self.summary.get("parameters", {})

    def __repr__(self) -> str:
        where = f" in {self.out}" if self.out else ""
        return f"<gearchaos {type(self).__name__}{where}: tables {', '.join(self._tables) or 'none'}>"


class SimulateResult(Result):
    """One operating point (``study.simulate``): the time history, Poincaré
    section and spectrum, the motion class, LLE and Floquet multipliers."""

    @property
    def omega(self) -> float:
        """Mesh frequency ratio Omega = w_h / w_n."""
        return float(self.summary["omega"])

    @property
    def rpm(self) -> Optional[float]:
        """Pinion speed, rpm (None without physical scales)."""
        v = self.summary.get("rpm")
        return None if v is None else float(v)

    @property
    def motion_class(self) -> str:
        """``period-1``, ``period-n``, ``quasi-periodic`` or ``chaotic``."""
        return str(self.summary["class"])

    @property
    def period(self) -> Optional[int]:
        """Period in mesh periods of a periodic motion (None otherwise)."""
        v = self.summary.get("period")
        return None if v is None else int(v)

    @property
    def lle(self) -> float:
        """Largest Lyapunov exponent, per unit of dimensionless time tau."""
        return float(self.summary["lle"])

    @property
    def lle_per_period(self) -> float:
        """Largest Lyapunov exponent per mesh period."""
        return float(self.summary["lle_per_period"])

    @property
    def floquet(self) -> Optional[np.ndarray]:
        """The Floquet multipliers of the periodic orbit (complex array),
        None where the motion is not periodic or no orbit was found."""
        f = self.summary.get("floquet")
        if not f or not f.get("floquet"):
            return None
        return np.array([complex(re, im) for re, im in f["floquet"]["multipliers"]])

    @property
    def dynamic_factor(self) -> float:
        """Peak over static mesh force."""
        return float(self.summary["dynamic_factor"])

    @property
    def impact_regime(self) -> str:
        """``no-impact``, ``single-sided`` or ``double-sided``."""
        return str(self.summary["impact_regime"])

    @property
    def time_history(self) -> Any:
        """The recorded time history (``time_history.csv``)."""
        return self.table("time_history")

    @property
    def poincare(self) -> Any:
        """The Poincaré section, one row per mesh period (``poincare.csv``)."""
        return self.table("poincare")

    @property
    def spectrum(self) -> Any:
        """Power spectrum of the mesh deflection (``spectrum.csv``)."""
        return self.table("spectrum")


class SweepResult(Result):
    """A parameter sweep (``study.sweep``): a row per point and direction,
    the bifurcation diagram's section values and the regime intervals."""

    @property
    def points(self) -> Any:
        """A row per point and direction (``points.csv``)."""
        return self.table("points")

    @property
    def bifurcation(self) -> Any:
        """Section values per point (``bifurcation.csv``)."""
        return self.table("bifurcation")

    @property
    def regimes(self) -> List[Dict[str, Any]]:
        """The intervals of one motion class, per direction."""
        return list(self.summary.get("regime_intervals", []))


class MapResult(Result):
    """A 2-D (or 3-D) stability map (``study.map``): a row per cell."""

    @property
    def cells(self) -> Any:
        """A row per cell (``map.csv``)."""
        return self.table("map")


class ContinuationResult(Result):
    """Periodic branches (``study.continue_``) with located bifurcations."""

    @property
    def branches(self) -> Any:
        """A row per continuation point (``branches.csv``)."""
        return self.table("branches")

    @property
    def bifurcations(self) -> List[Dict[str, Any]]:
        """The located bifurcations (``bifurcations.json``)."""
        b = self.data.get("bifurcations", [])
        return list(b.get("bifurcations", []) if isinstance(b, dict) else b)


class BasinsResult(Result):
    """Coexisting attractors (``study.basins``): the starts and the basins."""

    @property
    def starts(self) -> Optional[Any]:
        """A row per start (``starts.csv``; None for a scan)."""
        return self._has("starts")

    @property
    def scan(self) -> Optional[Any]:
        """A row per scan point (``basin_scan.csv``; None for one point)."""
        return self._has("basin_scan")


class OptimiseResult(Result):
    """A design search (``study.optimise``): the history of evaluations and
    the best design, with its stable windows."""

    @property
    def history(self) -> Optional[Any]:
        """Every design evaluation (``history.csv``)."""
        return self._has("history")

    @property
    def best(self) -> Dict[str, Any]:
        """The best design (``best.json``, or ``robust.json`` of a robust study)."""
        return self.data.get("best") or self.data.get("robust") or {}


class RunupResult(Result):
    """A transient run-up (``study.runup``)."""

    @property
    def runup(self) -> Any:
        """A row per mesh cycle section (``runup.csv``)."""
        return self.table("runup")

    @property
    def ramps(self) -> Optional[Any]:
        """The peak of each ramp time of a family (``ramps.csv``)."""
        return self._has("ramps")


class FrfResult(Result):
    """A frequency response by harmonic balance (``study.frf``)."""

    @property
    def frf(self) -> Any:
        """A row per speed (``frf.csv``)."""
        return self.table("frf")

    @property
    def modes(self) -> List[Any]:
        """The undamped modes in permanent contact."""
        return list(self.summary.get("modes", []))


class CertifyResult(Result):
    """A certification of a design band (``study.certify``)."""

    @property
    def scenarios(self) -> Optional[Any]:
        """A row per scenario (``certify.csv``)."""
        return self._has("certify")


class CalibrateResult(Result):
    """A calibration (``study.calibrate``): the fitted unknowns, whether the
    observations identify each, and the score before and after."""

    @property
    def unknowns(self) -> List[Dict[str, Any]]:
        """Per unknown: key, bounds, start, fitted value, ``identified``."""
        return list(self.data["calibration"]["unknowns"])

    @property
    def fitted(self) -> Dict[str, float]:
        """The fitted values by key."""
        return {u["key"]: float(u["fitted"]) for u in self.unknowns}

    @property
    def history(self) -> Any:
        """Every evaluation of the search (``history.csv``)."""
        return self.table("history")

    @property
    def calibrated_study(self) -> Optional[Path]:
        """``calibrated.toml`` of a kept folder: the study with the fitted values."""
        return self.out / "calibrated.toml" if self.out else None


KINDS: Dict[str, Type[Result]] = {
    "calibrate": CalibrateResult,
    "simulate": SimulateResult,
    "sweep": SweepResult,
    "map": MapResult,
    "continue": ContinuationResult,
    "basins": BasinsResult,
    "optimise": OptimiseResult,
    "runup": RunupResult,
    "frf": FrfResult,
    "certify": CertifyResult,
}


def read_folder(folder: Path, kept: bool, console: str = "", notes: Optional[List[str]] = None) -> Result:
    """The result set in ``folder``, as the class of the kind that wrote it."""
    marker = folder / MARKER
    if not marker.is_file():
        raise FileNotFoundError(f"{folder}: not a gearchaos result folder (no {MARKER})")
    with open(marker, encoding="utf-8") as f:
        kind = str(json.load(f).get("kind", ""))
    cls = KINDS.get(kind, Result)
    return cls(folder, kind, kept, console, notes)


def read_results(path: Union[str, Path]) -> Result:
    """Reads a result folder the command line (or ``out=``) wrote."""
    return read_folder(Path(path), True)
