"""The course bundle that the site offers (run after ``make book``), followed as a newcomer would:
the ``sbrlib`` wheel installed alone in a fresh virtual environment, then the README's two
commands run in the unzipped copy, and Chapter 1 executed in the environment they set up.

The two share one virtual environment, the bundle's ``.venv``, built once from the package
registries: the wheel first, alone (with the course's tested versions as constraints), then the
README's first command, run as written, adds what the lab extra needs to it. (A test that needs
the other's environment makes it itself, so either also runs alone.) They are the site checks'
slowest tests.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

import pytest

from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import STRICT_VARIABLE

pytestmark = pytest.mark.site

ROOT = Path(__file__).resolve().parents[1]
BUNDLE = ROOT / "_build" / "html" / "learning-to-balance.zip"
CHAPTERS = sorted(path.name for path in chapter_notebooks())


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory) -> Path:
    if not BUNDLE.exists():
        pytest.fail(f"{BUNDLE} is missing: run `make book` first")
    folder = tmp_path_factory.mktemp("download")
    with zipfile.ZipFile(BUNDLE) as archive:
        archive.extractall(folder)
    return folder / "learning-to-balance"


def _run(command, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    assert result.returncode == 0, \
        f"{command} failed:\n{result.stdout[-3000:]}{result.stderr[-3000:]}"
    return result


def test_the_bundle_holds_the_edition_the_wheel_and_its_instructions(unzipped):
    assert sorted(path.name for path in (unzipped / "edition").iterdir()) == CHAPTERS
    for chapter in CHAPTERS:  # the student edition: no solution survives
        cells = json.loads((unzipped / "edition" / chapter).read_text())["cells"]
        assert not any("solution" in cell["metadata"].get("tags", []) and
                       "NotImplementedError" not in "".join(cell["source"]) for cell in cells)
    wheel, = unzipped.glob("sbrlib-*-py3-none-any.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    shipped = {f"sbrlib/models/{path.name}" for path in (ROOT / "sbrlib" / "models").iterdir()}
    assert shipped <= names and "sbrlib/test_install.py" in names
    assert (unzipped / "requirements.txt").read_text().splitlines()[-2:] == [
        f"./{wheel.name}[lab]", "torch==2.13.0"]
    readme = (unzipped / "README.md").read_text()
    assert "download.pytorch.org/whl/cpu" in readme and "Windows" in readme


def _wheel_alone(folder: Path) -> str:
    """The Python of ``folder/.venv``, made there with the wheel installed alone."""
    wheel, = folder.glob("sbrlib-*.whl")
    _run([sys.executable, "-m", "venv", str(folder / ".venv")])
    python = str(folder / ".venv" / "bin" / "python")
    # the course's tested versions as constraints: torch 2.13.0 is the CPU wheel here
    _run([python, "-m", "pip", "install", "--quiet", "--no-compile", str(wheel), "-c",
          str(ROOT / "requirements.txt")], timeout=900)
    return python


def test_the_wheel_installs_alone_and_plays_every_env_and_shipped_policy(unzipped):
    python = _wheel_alone(unzipped)
    check = _run([python, "-m", "sbrlib.test_install"], timeout=300).stdout
    assert check.rstrip().endswith("all good") and "MISSING\n" not in check.split("optional")[0]
    assert 'optional [lab]: incomplete (jupyterlab: MISSING' in check  # alone: no extras
    for line in ("env sbrlib/SelfBalancingRobot-v0", "env sbrlib/BallChase-v0",
                 "policy imitation", "policy ballchase-network", "policy robot-dqn"):
        assert line in check, check
    every_module = ("import importlib, pkgutil, sbrlib; "
                    "[importlib.import_module(m.name) for m in "
                    "pkgutil.walk_packages(sbrlib.__path__, 'sbrlib.')]")
    _run([python, "-c", every_module], timeout=300)


def _as_a_student() -> dict[str, str]:
    """This environment without the tests' strict checks: a student's checks report."""
    return {key: value for key, value in os.environ.items() if key != STRICT_VARIABLE}


def _answer(url: str, server: subprocess.Popen, wait: float = 60) -> dict:
    """The JSON that ``url`` answers once the server accepts connections."""
    deadline = time.monotonic() + wait
    while True:
        try:
            return json.load(urllib.request.urlopen(url, timeout=10))
        except urllib.error.URLError as error:
            assert server.poll() is None, "JupyterLab stopped"
            assert time.monotonic() < deadline, f"no answer from {url}: {error}"
            time.sleep(0.5)


def _bash_block(readme: str) -> list[str]:
    """The lines of the README's first bash block: the two commands for Linux and macOS."""
    return re.search(r"```bash\n(.*?)```", readme, re.S)[1].strip().splitlines()


def test_the_readme_s_two_commands_open_jupyterlab_on_the_workspace_and_chapter_1_runs(
        unzipped):
    set_up, open_lab = _bash_block((unzipped / "README.md").read_text())
    if not (unzipped / ".venv").exists():  # run alone: the environment the other test makes
        _wheel_alone(unzipped)
    _run(["bash", "-c", set_up], cwd=unzipped, timeout=1200)
    # this machine, not the command: the browser JupyterLab opens is `true`, which opens
    # nothing, and where the tests run as root, JupyterLab is told that root may run it
    config = unzipped.parent / "jupyter-config"
    config.mkdir()
    (config / "jupyter_server_config.json").write_text('{"ServerApp": {"allow_root": true}}')
    environment = _as_a_student() | {"BROWSER": "true", "JUPYTER_CONFIG_DIR": str(config),
                                     "JUPYTER_RUNTIME_DIR": str(unzipped / ".run")}
    lab = subprocess.Popen(["bash", "-c", open_lab], cwd=unzipped, env=environment,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           start_new_session=True)
    try:
        url = None
        deadline = time.monotonic() + 120
        while url is None and time.monotonic() < deadline:
            line = lab.stdout.readline()
            if not line and lab.poll() is not None:
                break
            found = re.search(r"(http://(?:localhost|127\.0\.0\.1):\d+/)lab\?token=(\w+)", line)
            url = found and found.groups()
        assert url, "JupyterLab did not say where it serves"
        base, token = url
        contents = _answer(f"{base}api/contents?token={token}", lab)
        assert sorted(item["name"] for item in contents["content"]
                      if item["type"] == "notebook") == CHAPTERS
        settings = unzipped / "workspace" / ".jupyter" / "lab" / "user-settings"
        assert any(settings.rglob("*.jupyterlab-settings"))
    finally:
        if lab.poll() is None:
            os.killpg(lab.pid, signal.SIGTERM)
            lab.wait(timeout=30)
    chapter = unzipped / "workspace" / "01_discounted_rewards.ipynb"
    # nbclient's command line, in the environment the README set up
    run = _run([str(unzipped / ".venv" / "bin" / "jupyter"), "execute", str(chapter)],
               cwd=chapter.parent, env=_as_a_student(), timeout=300)
    assert "error" not in run.stdout.lower(), run.stdout
