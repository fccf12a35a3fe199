"""Type stubs of the extension module (python/src/lib.rs)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

def commands() -> List[Dict[str, Any]]:
    """Every command and its declared arguments (id, kind, help, positional,
    required, default, choices, key)."""

def execute(
    command: str,
    args: Dict[str, Any],
    progress: Optional[Callable[[int, int, str], Any]] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Runs a command with its arguments by command-line id; returns
    ``{"said": str, "notes": [str]}``. The GIL is released while it runs;
    Ctrl-C raises KeyboardInterrupt after the run stopped and its staging
    folders are removed."""

def load(path: Union[str, PathLike[str]], set: Sequence[str] = ...) -> Dict[str, Any]:
    """Validates a study file with ``KEY=VALUE`` overrides; returns its name,
    kind and file."""

def version() -> str:
    """The package's version."""
