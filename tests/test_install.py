"""Installing dronenav as a user does: an sdist and a manylinux wheel from ``python -m build``,
a wheel installed into a fresh venv on a PATH with no C compiler, and an install whose C cores
could not be built (a failing compiler), which still flies on the pure-Python references."""

from __future__ import annotations

import json
import os
import platform
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from dronenav.planning._kernels import SLOW_WARNING
from tests.support import ROOT, require

MISSION = ["mission", "--map", "medium0", "--goal", "-2", "-1", "5", "--json"]
COMPILERS = ("cc", "gcc", "clang", "c99")


def run(command: list[str | Path], *, env: dict[str, str] | None = None, timeout: float = 600):
    """``command`` run to its end (it must succeed), its output captured."""
    done = subprocess.run(
        [str(c) for c in command],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
        check=False,
    )
    assert done.returncode == 0, (
        f"{command} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}"
    )
    return done


def build(out: Path, *, env: dict[str, str] | None = None) -> None:
    """The sdist and, built from it, the wheel of this checkout, into ``out``."""
    modules = subprocess.run([sys.executable, "-c", "import build"], capture_output=True)
    require(modules.returncode == 0, "the 'build' package (pip install build)")
    run([sys.executable, "-m", "build", "-o", out, ROOT], env=env)


def fresh_venv(where: Path) -> Path:
    """A new venv's ``bin`` folder."""
    run([sys.executable, "-m", "venv", where])
    return where / "bin"


def no_compiler_env(bin_dir: Path) -> dict[str, str]:
    """The environment of a user without a C compiler: PATH holds the venv's programs alone."""
    env = {k: v for k, v in os.environ.items() if k not in ("CC", "CI", "PYTHONPATH")}
    env["PATH"] = str(bin_dir)
    assert not any(shutil.which(c, path=env["PATH"]) for c in COMPILERS)
    return env


def fly_mission(bin_dir: Path) -> tuple[dict, str]:
    """The JSON report and stderr of ``dronenav mission`` flown by the venv's command."""
    done = run([bin_dir / "dronenav", *MISSION], env=no_compiler_env(bin_dir), timeout=300)
    report = json.loads(done.stdout)
    assert report["success"] is True and report["goals"][0]["reached"] is True, report
    return report, done.stderr


@pytest.mark.slow
@pytest.mark.timeout(1200)
def test_a_manylinux_wheel_installs_and_flies_without_a_compiler(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    build(dist, env={**os.environ, "DRONENAV_REQUIRE_EXTENSIONS": "1"})
    sdists, wheels = list(dist.glob("*.tar.gz")), list(dist.glob("*.whl"))
    assert len(sdists) == 1 and len(wheels) == 1, list(dist.iterdir())
    names = zipfile.ZipFile(wheels[0]).namelist()
    assert any(re.fullmatch(r"dronenav/planning/_kernels/_jps\..*\.so", n) for n in names)

    auditwheel = shutil.which("auditwheel", path=os.path.dirname(sys.executable))
    require(auditwheel is not None, "auditwheel (pip install auditwheel patchelf)")
    assert auditwheel is not None
    shown = run([auditwheel, "show", wheels[0]]).stdout
    tag = re.search(rf'"(manylinux_\d+_\d+_{platform.machine()})"', shown)
    assert tag is not None, shown
    run([auditwheel, "repair", "-w", tmp_path / "wheelhouse", wheels[0]])
    (repaired,) = (tmp_path / "wheelhouse").glob("*.whl")
    assert tag.group(1) in repaired.name
    if repaired.name.startswith("dronenav-0.1.0-cp311-cp311-") and "x86_64" in repaired.name:
        for doc in (ROOT / "README.md", ROOT / "docs" / "install.md"):  # the name they give
            assert f"pip install {repaired.name}\n" in doc.read_text(), doc

    bin_dir = fresh_venv(tmp_path / "venv")
    run([bin_dir / "python", "-m", "pip", "install", "-q", repaired], env=no_compiler_env(bin_dir))
    _, stderr = fly_mission(bin_dir)
    assert SLOW_WARNING not in stderr  # the wheel's compiled core is the one in use


@pytest.mark.slow
@pytest.mark.timeout(1200)
def test_an_install_with_a_failing_compiler_flies_on_the_python_references(tmp_path: Path) -> None:
    # A compiler that fails every call, as a missing one does: the build leaves the cores out.
    # The wheel is built from the sdist (python -m build's way), in a clean folder: a build/
    # folder in the checkout could hand setuptools a core compiled earlier.
    env = {**os.environ, "CC": "false"}
    dist = tmp_path / "dist"
    build(dist, env=env)
    (wheel,) = dist.glob("*.whl")
    assert not [n for n in zipfile.ZipFile(wheel).namelist() if n.endswith((".so", ".pyd"))]

    bin_dir = fresh_venv(tmp_path / "venv")
    test_deps = ["pytest>=8", "hypothesis>=6.100", "pytest-timeout>=2.3"]
    quiet = no_compiler_env(bin_dir)
    run([bin_dir / "python", "-m", "pip", "install", "-q", wheel, *test_deps], env=quiet)
    _, stderr = fly_mission(bin_dir)
    assert stderr.splitlines().count(SLOW_WARNING) == 1, stderr

    # The lab's tests and grid_path's, on that install (this checkout's tests, its dronenav).
    # Tests of the C core itself are skipped there: it is missing on purpose.
    tests = [
        "tests/planning/test_lab.py",
        "tests/planning/test_grid_path.py",
        "tests/planning/test_jps_reference.py",
    ]
    done = subprocess.run(
        [
            bin_dir / "python",
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-m",
            "not slow",
            *tests,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=quiet,
        timeout=900,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert re.search(r"\b\d+ passed", done.stdout), done.stdout[-2000:]
    located = run(
        [bin_dir / "python", "-c", "import dronenav; print(dronenav.__file__)"], env=quiet
    )
    assert str(tmp_path) in located.stdout  # the venv's dronenav, not this checkout's
