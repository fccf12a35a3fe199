"""Tables: the CSV files of a result folder as numpy columns.

A table has exactly the columns of its CSV file, in order. Whole-number
columns become ``int64`` arrays, numeric columns ``float64`` (an empty cell
is NaN), text columns (a motion class) arrays of ``str``. Where pandas is
installed a table is a ``pandas.DataFrame`` (``set_options(tables=...)``
chooses), else a :class:`Table`.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Dict, Iterator, List, Union

import numpy as np

_OPTIONS = {"tables": "auto"}


def set_options(*, tables: str = "auto") -> None:
    """Chooses what tables are: ``"pandas"`` (DataFrames; pandas must be
    installed), ``"numpy"`` (:class:`Table` of numpy columns) or ``"auto"``
    (DataFrames where pandas is installed)."""
    if tables not in ("auto", "pandas", "numpy"):
        raise ValueError(f"tables = {tables!r}; accepted: 'auto', 'pandas' or 'numpy'")
    if tables == "pandas":
        import pandas  # noqa: F401  (fails here, not at the first table)
    _OPTIONS["tables"] = tables


class Table:
    """Columns of equal length, by name, in the CSV file's order.

    ``table["omega"]`` is a numpy array; ``len(table)`` the number of rows;
    ``table.columns`` the names; ``table.to_pandas()`` a DataFrame.
    """

    def __init__(self, columns: Dict[str, np.ndarray]) -> None:
        lengths = {len(v) for v in columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"columns of unequal lengths {sorted(lengths)}")
        self._columns = dict(columns)

    @property
    def columns(self) -> List[str]:
        """The column names, in order."""
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; the columns are {', '.join(self._columns)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._columns

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(next(iter(self._columns.values()))) if self._columns else 0

    def __repr__(self) -> str:
        return f"Table({len(self)} rows: {', '.join(self._columns)})"

    def to_dict(self) -> Dict[str, np.ndarray]:
        """The columns as a dict of numpy arrays."""
        return dict(self._columns)

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self._columns, columns=self.columns)


def _column(values: List[str]) -> np.ndarray:
    """One column's cells as the narrowest of int64, float64 and str."""
    try:
        return np.array([int(v) for v in values], dtype=np.int64)
    except ValueError:
        pass
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def read_table(path: Union[str, Path]) -> Table:
    """The CSV file at ``path`` as a :class:`Table` (always numpy)."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        return Table({})
    header, body = rows[0], rows[1:]
    ragged = [i + 2 for i, r in enumerate(body) if len(r) != len(header)]
    if ragged:
        raise ValueError(f"{path}: line {ragged[0]} has not the {len(header)} cells of the header")
    cols = list(zip(*body)) if body else [() for _ in header]
    return Table({name: _column(list(c)) for name, c in zip(header, cols)})


def as_frame(table: Table) -> Any:
    """``table`` as the chosen kind (:func:`set_options`)."""
    mode = _OPTIONS["tables"]
    if mode == "numpy":
        return table
    try:
        import pandas  # noqa: F401
    except ImportError:
        if mode == "pandas":
            raise
        return table
    return table.to_pandas()
