"""A C++ program links the installed kernel with find_package(aeroqp) and runs a GIRONA500 control loop.

The kernel comes from the build tree of this installation (`make test` sets AEROQP_BUILD_DIR), installed
with `cmake --install --component cpp`; the model travels as an aeroqp-chain file written from Python.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

import aeroqp as aq

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _build_dir() -> pathlib.Path:
    env = os.environ.get("AEROQP_BUILD_DIR")
    if env:
        path = (ROOT / env).resolve()
        assert (path / "CMakeCache.txt").exists(), f"AEROQP_BUILD_DIR={env} is not a configured build tree"
        return path
    for candidate in ("build/dev", "build/py"):
        if (ROOT / candidate / "CMakeCache.txt").exists():
            return ROOT / candidate
    pytest.skip("no configured aeroqp build tree (set AEROQP_BUILD_DIR)")


def _run(cmd: list[str]) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_cpp_example_links_installed_package_and_converges(tmp_path):
    cmake = shutil.which("cmake")
    assert cmake, "cmake is required"
    build = _build_dir()
    prefix = tmp_path / "prefix"
    _run([cmake, "--install", str(build), "--component", "cpp", "--prefix", str(prefix)])
    assert (prefix / "lib" / "cmake" / "aeroqp" / "aeroqpConfig.cmake").exists()
    cmeel = _run([sys.executable, "-m", "cmeel", "cmake"]).strip()
    example = tmp_path / "example"
    _run([cmake, "-S", str(ROOT / "examples" / "cpp"), "-B", str(example), f"-DCMAKE_PREFIX_PATH={prefix};{cmeel}"])
    _run([cmake, "--build", str(example), "-j2"])

    chain = tmp_path / "girona500.chain"
    aq.models.load("girona500").save_chain(chain)
    out = _run([str(example / "girona500_loop"), str(chain), "1500"])
    assert "limit violations 0" in out
