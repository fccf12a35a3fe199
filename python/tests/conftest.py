"""Shared fixtures: the repository (the bundled studies) and the command
line binary that `cargo test --release` built, to compare with."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def in_repo(monkeypatch):
    """Every test runs in the repository root, so study paths (which the
    result files record) are the same for the package and the binary."""
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="session")
def cli():
    """Runs the gearchaos binary (GEARCHAOS_BIN, else target/release)."""
    exe = Path(os.environ.get("GEARCHAOS_BIN", ROOT / "target" / "release" / "gearchaos"))
    if not exe.is_file():
        pytest.fail(f"no gearchaos binary at {exe}: run `cargo build --release` (or set GEARCHAOS_BIN)")

    def run(*args):
        p = subprocess.run([str(exe), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        return p.stdout

    return run


def manifest(folder):
    """The files of a result set with their sizes and digests (the marker
    the tool writes), without the tool's version."""
    with open(Path(folder) / ".gearchaos-result.json", encoding="utf-8") as f:
        m = json.load(f)
    return m["kind"], m["files"]
