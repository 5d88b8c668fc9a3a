"""The install check, run as a student runs it: ``python -m sbrlib.test_install``."""

import subprocess
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement

from sbrlib import test_install

PYPROJECT = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())


def test_install_check_lists_every_declared_package_and_plays_every_env_and_policy():
    result = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m",
                             "sbrlib.test_install"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    listed = [line.split()[0] for line in result.stdout.splitlines()[2:]
              if not line.startswith(("optional", "env", "policy", "the expert", "all good"))]
    assert listed == [Requirement(line).name for line in PYPROJECT["project"]["dependencies"]]
    optional = {line.split("]")[0].removeprefix("optional ["): line.split(": ", 1)[1]
                for line in result.stdout.splitlines() if line.startswith("optional")}
    assert list(optional) == list(PYPROJECT["project"]["optional-dependencies"])
    # the course's tested set holds lab, book and test; sb3 is the benchmarks' own
    assert [optional[extra] for extra in ("lab", "book", "test")] == ["complete"] * 3
    assert optional["sb3"] == "complete" or optional["sb3"].endswith('pip install "sbrlib[sb3]"')
    assert result.stdout.count("\nenv sbrlib/") == 3 and result.stdout.count("\npolicy ") == 9
    assert result.stdout.rstrip().endswith("all good") and result.stderr == ""


def test_declared_groups_are_the_pyprojects_without_sbrlib_itself():
    groups = test_install.declared()
    assert [str(r) for r in groups[test_install.REQUIRED]] == [
        str(Requirement(line)) for line in PYPROJECT["project"]["dependencies"]]
    assert "jupyterlab" in [r.name for r in groups["lab"]]
    assert "sbrlib" not in [r.name for r in groups["book"]]  # book includes sbrlib[lab]


def test_missing_and_out_of_range_packages_are_named(monkeypatch):
    installed = {"sbrlib": "0.1.0", "numpy": "1.20.0", "torch": "2.13.0+cpu"}

    def version(name):
        if name not in installed:
            raise test_install.PackageNotFoundError(name)
        return installed[name]

    monkeypatch.setattr(test_install, "version", version)
    wanted = [Requirement("numpy>=1.26,<3"), Requirement("torch>=2.4,<3"),
              Requirement("pymunk==7.4.0")]
    assert test_install.problems(wanted) == ["numpy: 1.20.0 (needs <3,>=1.26)",
                                             "pymunk: MISSING"]
    assert not test_install.report_packages()  # a required package missing fails the check
