"""A student's workspace: the student edition, copied once, never overwritten.

:func:`update_workspace` copies each chapter of the student edition into the workspace folder
under its own name (``03_pid_expert.ipynb``) when no file of that name is there. It never writes
onto a file that exists. When a chapter has changed since the version the workspace last
received, the new version arrives beside the student's, as ``03_pid_expert (updated).ipynb``
(``(updated 2)``, ``(updated 3)``, ... if that name is taken), and the command says so. What the
workspace received is recorded in :data:`RECORD` inside it (each chapter's SHA-256), so an
unchanged chapter is not delivered again.

The workspace also holds the Jupyter configuration that ``make lab`` starts JupyterLab with
(:data:`SETTINGS`, under ``.jupyter``), each file written only where absent, so that a workspace
made before a file was shipped receives it at its next start: the widget manager saves widget
state with the notebook, and the server keeps the saved state of the widgets the outputs still
show when a save lacks it (:mod:`sbrlib.course.instructor.widget_state`), so a saved chapter
shows its sliders when it is opened again, however often it was saved.
:func:`lab_environment` points a Jupyter server at that configuration; :func:`serve_lab` starts
such a JupyterLab on 127.0.0.1 for a program to drive (the browser tests and
``benchmarks/lab_run_all.py``).

Usage: ``python -m sbrlib.course.instructor.workspace EDITION WORKSPACE [--lab | --then COMMAND
...]``; with ``--lab`` it then opens JupyterLab on the workspace with those settings (``make lab``
and the course bundle's README do), with ``--then`` it runs any command with them (a JupyterHub
starts each student's server so, ``hub/jupyterhub_config.py``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from sbrlib.course.instructor.widget_state import keep_widget_state
from sbrlib.course.student.checks import STRICT_VARIABLE

#: inside the workspace: what it received, chapter file name -> SHA-256 of the file's bytes
RECORD = Path(".course") / "received.json"
#: inside the workspace: the Jupyter configuration folder the server reads (besides the user's)
CONFIG_DIR = Path(".jupyter")
#: inside the workspace: the folder JupyterLab reads its user settings from
SETTINGS_DIR = CONFIG_DIR / "lab" / "user-settings"
#: the configuration shipped, by file inside the workspace: the widget manager saves widget state,
#: and the server keeps what a save of a reopened notebook drops
SETTINGS = {
    SETTINGS_DIR / "@jupyter-widgets" / "jupyterlab-manager" / "plugin.jupyterlab-settings":
        {"saveState": True},
    CONFIG_DIR / "jupyter_server_config.json":
        {"ContentsManager": {
            "pre_save_hook": f"{keep_widget_state.__module__}.{keep_widget_state.__name__}"}},
}


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _free_name(folder: Path, stem: str, suffix: str) -> Path:
    """The first of ``STEM (updated)SUFFIX``, ``STEM (updated 2)SUFFIX``, ... not in ``folder``."""
    number = 1
    while True:
        label = "updated" if number == 1 else f"updated {number}"
        path = folder / f"{stem} ({label}){suffix}"
        if not path.exists():
            return path
        number += 1


def update_workspace(edition: Path, workspace: Path) -> list[str]:
    """Bring the chapters of ``edition`` (a folder of notebooks) into ``workspace``, writing no
    file that exists; returns one line per file written, saying what and why."""
    workspace.mkdir(parents=True, exist_ok=True)
    record_path = workspace / RECORD
    received = json.loads(record_path.read_text()) if record_path.exists() else {}
    said = []
    for chapter in sorted(edition.glob("*.ipynb")):
        data = chapter.read_bytes()
        digest, target = _digest(data), workspace / chapter.name
        if not target.exists():
            target.write_bytes(data)
            said.append(f"added {target}")
        elif received.get(chapter.name) != digest and _digest(target.read_bytes()) != digest:
            copies = sorted(workspace.glob(f"{chapter.stem} (updated*){chapter.suffix}"))
            if not any(_digest(copy.read_bytes()) == digest for copy in copies):
                update = _free_name(workspace, chapter.stem, chapter.suffix)
                update.write_bytes(data)
                said.append(f"{chapter.stem} has changed: its new version is {update}; your "
                            f"{target.name} is as you left it")
        received[chapter.name] = digest
    for name, value in SETTINGS.items():
        path = workspace / name
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value, indent=2) + "\n")
            said.append(f"added {path}")
    record_path.parent.mkdir(exist_ok=True)
    record_path.write_text(json.dumps(received, indent=1, sort_keys=True) + "\n")
    return said


def lab_environment(config: Path) -> dict[str, str]:
    """The environment variables by which a Jupyter server (JupyterLab, a JupyterHub's
    single-user server) started with them reads the Jupyter configuration folder ``config``, laid
    out as a workspace's :data:`CONFIG_DIR`: its server configuration, ahead of the folders of a
    ``JUPYTER_CONFIG_PATH`` already set, and its JupyterLab user settings."""
    config = config.resolve()
    folders = [str(config)]
    if os.environ.get("JUPYTER_CONFIG_PATH"):
        folders.append(os.environ["JUPYTER_CONFIG_PATH"])
    return {"JUPYTER_CONFIG_PATH": os.pathsep.join(folders),
            "JUPYTERLAB_SETTINGS_DIR": str(config / SETTINGS_DIR.relative_to(CONFIG_DIR))}


def serve_lab(root: Path, config: Path, scratch: Path,
              wait: float = 60.0) -> tuple[str, subprocess.Popen]:
    """JupyterLab serving ``root`` on a free port of 127.0.0.1, with no token, no browser and no
    news, its configuration read from ``config`` (see :func:`lab_environment`; a workspace's
    :data:`CONFIG_DIR` gives JupyterLab as ``make lab`` starts it), its runtime files and
    remembered layout kept in ``scratch`` (so that no notebook opened before is restored beside
    the one a program opens), its app reachable from the page as ``window.jupyterapp``, and its
    kernels running as a student's (checks report: no ``SBRLIB_CHECKS``).

    Returns its URL, once it answers, and its process, which the caller stops.

    Raises:
        RuntimeError: it did not answer within ``wait`` seconds (the process is killed).
    """
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    environment = {key: value for key, value in os.environ.items() if key != STRICT_VARIABLE}
    environment |= lab_environment(config) | {
        "JUPYTERLAB_WORKSPACES_DIR": str(scratch), "JUPYTER_RUNTIME_DIR": str(scratch)}
    server = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
         f"--port={port}", "--IdentityProvider.token=", "--ServerApp.password=",
         f"--ServerApp.root_dir={root}", "--LabApp.news_url=", "--ServerApp.open_browser=False",
         "--LabApp.expose_app_in_browser=True"],
        env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        try:
            urllib.request.urlopen(url + "api", timeout=1)
            return url, server
        except OSError:
            time.sleep(0.5)
    server.kill()
    server.wait()
    raise RuntimeError(f"JupyterLab did not answer at {url} within {wait:.0f} s")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])  # its first paragraph
    parser.add_argument("edition", type=Path, help="folder of the student edition")
    parser.add_argument("workspace", type=Path, help="the student's workspace folder")
    start = parser.add_mutually_exclusive_group()
    start.add_argument("--lab", action="store_true",
                       help="then open JupyterLab on the workspace, with its settings")
    start.add_argument("--then", nargs=argparse.REMAINDER, metavar="COMMAND",
                       help="then run COMMAND (all that follows) with the workspace's settings, "
                            "e.g. a JupyterHub's single-user server")
    args = parser.parse_args(argv)
    said = update_workspace(args.edition, args.workspace)
    print("\n".join(said) if said else f"{args.workspace} is up to date", flush=True)
    command = ([sys.executable, "-m", "jupyterlab", f"--notebook-dir={args.workspace}"]
               if args.lab else args.then)
    if not command:
        return 0
    environment = os.environ | lab_environment(args.workspace / CONFIG_DIR)
    if os.name == "posix":  # the command takes this process's place: its PID, its signals
        os.execvpe(command[0], command, environment)
    try:
        return subprocess.run(command, env=environment).returncode
    except KeyboardInterrupt:  # Ctrl+C stops JupyterLab, which says so itself
        return 0


if __name__ == "__main__":
    sys.exit(main())
