"""The provenance record stored in model configs (and later reports)."""

from __future__ import annotations

import json
import platform
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from agents.provenance import LIBRARIES, provenance

ROOT = Path(__file__).resolve().parents[3]


def test_provenance_records_versions() -> None:
    info = provenance()
    assert set(info) == {"deck_landing", "git_revision", "git_dirty", "python", *LIBRARIES,
                         "blas", "cpu"}
    assert info["python"] == platform.python_version()
    assert info["numpy"] == np.__version__
    assert json.loads(json.dumps(info)) == info


def test_provenance_records_blas_and_cpu(monkeypatch) -> None:
    from predictor._lib.blas import blas_info

    monkeypatch.setenv("OPENBLAS_CORETYPE", "Haswell")  # recorded as set, whatever loaded
    blas = provenance()["blas"]
    assert blas == blas_info()
    assert {"vendor", "version", "core_type", "threads", "coretype_override", "filepath",
            "pools"} <= set(blas)
    assert blas["coretype_override"] == "Haswell"
    assert isinstance(blas["vendor"], str) and isinstance(blas["threads"], int)
    cpu = provenance()["cpu"]
    assert cpu is None or (isinstance(cpu, str) and cpu.strip() == cpu and cpu)
    if Path("/proc/cpuinfo").is_file() and "model name" in Path("/proc/cpuinfo").read_text():
        assert isinstance(cpu, str)


def test_cpu_model_is_none_without_cpuinfo(monkeypatch) -> None:
    import builtins

    from predictor._lib import provenance as prov

    real_open = builtins.open

    def no_cpuinfo(path, *args, **kwargs):
        if str(path) == "/proc/cpuinfo":
            raise FileNotFoundError(path)
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", no_cpuinfo)
    assert prov.cpu_model() is None


@pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(),
                    reason="not a git checkout")
def test_git_revision_is_the_checkouts_head() -> None:
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()
    info = provenance()
    assert info["git_revision"] == head
    assert isinstance(info["git_dirty"], bool)


def test_every_package_has_the_installed_version(monkeypatch) -> None:
    from importlib import metadata

    import agents
    import deck_env
    import predictor
    from predictor._lib import provenance as prov

    try:
        installed = metadata.version("deck-landing")
    except metadata.PackageNotFoundError:
        installed = "unknown"
    assert predictor.__version__ == deck_env.__version__ == agents.__version__ == installed

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(prov.metadata, "version", missing)
    assert prov.package_version() == "unknown"
    assert deck_env.__version__ == "unknown"  # looked up when asked, not frozen at import
