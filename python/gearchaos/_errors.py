"""The exceptions of gearchaos: every failure of a run is one of these.

``InputError`` and ``StudyError`` are bad input (the command line's exit
status 2); ``ComputationError`` a failed computation or write (status 1).
The message is the command line's one-paragraph error.
"""

from __future__ import annotations

from typing import Optional


class GearchaosError(Exception):
    """Any failure of a gearchaos run.

    Attributes:
        message: the one-paragraph error, as the command line prints it.
        exit_code: the command line's exit status for it (2 bad input,
            1 a failed computation or write).
    """

    def __init__(self, message: str, *, exit_code: int = 1, **_ignored: object) -> None:
        super().__init__(message)
        self.message = message
        self.exit_code = exit_code


class InputError(GearchaosError, ValueError):
    """Bad input that is not a study key: an option's value, a result folder
    that cannot be used, a search of another study."""

    def __init__(self, message: str, *, exit_code: int = 2, **_ignored: object) -> None:
        super().__init__(message, exit_code=exit_code)


class StudyError(InputError):
    """A study file, key or override that cannot be used.

    Attributes:
        file: the study file at fault (None when an override is).
        line: the 1-based line of the key in ``file``, when found.
        key: the dotted study key at fault (``mesh.damping_ratio``), if any.
        range: what is accepted (``0 < value <= 1``), when the rule states it.
        override: the override at fault (``--set KEY=VALUE``), if it is one.
    """

    def __init__(
        self,
        message: str,
        *,
        exit_code: int = 2,
        file: Optional[str] = None,
        line: Optional[int] = None,
        key: Optional[str] = None,
        range: Optional[str] = None,
        override: Optional[str] = None,
        **_ignored: object,
    ) -> None:
        super().__init__(message, exit_code=exit_code)
        self.file = file
        self.line = line
        self.key = key
        self.range = range
        self.override = override


class ComputationError(GearchaosError, RuntimeError):
    """A computation that failed (a diverging simulation, every point of a
    sweep failed, no periodic branch) or results that could not be written."""
