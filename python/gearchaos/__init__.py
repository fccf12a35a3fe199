"""gearchaos from Python: periodic, quasi-periodic or chaotic motion of a
helical gear pair with backlash.

>>> import gearchaos as gc
>>> study = gc.load("studies/seed.toml", set={"mesh.damping_ratio": 0.05})
>>> r = study.simulate(omega=0.5)
>>> r.motion_class, r.lle, r.dynamic_factor
>>> s = study.sweep(param="omega", start=0.2, stop=1.2, points=60, direction="both")
>>> s.points  # a DataFrame where pandas is installed: the columns of points.csv

Every method runs the command line's command of the same name through
the library (same validation, messages and result files), with the GIL
released and the library's threads (``threads=`` sets how many). Ctrl-C
stops a run cleanly with ``KeyboardInterrupt`` and no partial folder.
Units: the study's (SI or named in the key: ``_mm``, ``_um``, ``_rpm``);
Omega is the mesh frequency ratio w_h / w_n, tau = w_n t.
"""

from . import _core
from ._errors import ComputationError, GearchaosError, InputError, StudyError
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
    read_results,
)
from ._study import Study, execute, load, report
from ._tables import Table, read_table, set_options

__version__: str = _core.version()


def commands() -> list:
    """Every command of the command line with its arguments (id, kind,
    help, default, choices, the study key it overrides)."""
    return _core.commands()


__all__ = [
    "BasinsResult",
    "CalibrateResult",
    "CertifyResult",
    "ComputationError",
    "ContinuationResult",
    "FrfResult",
    "GearchaosError",
    "InputError",
    "MapResult",
    "OptimiseResult",
    "Result",
    "RunupResult",
    "SimulateResult",
    "Study",
    "StudyError",
    "SweepResult",
    "Table",
    "commands",
    "execute",
    "load",
    "read_results",
    "read_table",
    "report",
    "set_options",
]
