"""The layer contract of pyproject.toml holds: no module imports from a layer above it.

`lint-imports` (import-linter) reads ``[tool.importlinter]``; a broken contract exits 1 and names the
import chain.  The second test makes sure the check is not vacuous: a contract that forbids a real import
(model -> io) must be reported broken.
"""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _lint(config: Path | None = None):
    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.fail("lint-imports is not installed: pip install -e '.[test]' installs import-linter")
    cmd = [exe, "--no-cache"] + (["--config", str(config)] if config else [])
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_layers_contract_kept():
    r = _lint()
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 broken" in r.stdout


def test_inverted_contract_is_reported(tmp_path):
    cfg = tmp_path / "inverted.toml"
    cfg.write_text('[tool.importlinter]\nroot_package = "nrotor"\n\n'
                   '[[tool.importlinter.contracts]]\nname = "io above model (false on purpose)"\n'
                   'type = "layers"\nlayers = ["nrotor.io", "nrotor.model"]\n')
    r = _lint(cfg)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "BROKEN" in r.stdout
    assert "nrotor.model" in r.stdout
