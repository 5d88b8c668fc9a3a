"""A student's workspace: the student edition, copied once, never overwritten.

:func:`update_workspace` copies each chapter of the student edition into the workspace folder
under its own name (``03_pid_expert.ipynb``) when no file of that name is there. It never writes
onto a file that exists. When a chapter has changed since the version the workspace last
received, the new version arrives beside the student's, as ``03_pid_expert (updated).ipynb``
(``(updated 2)``, ``(updated 3)``, ... if that name is taken), and the command says so. What the
workspace received is recorded in :data:`RECORD` inside it (each chapter's SHA-256), so an
unchanged chapter is not delivered again.

The workspace also holds the JupyterLab settings that ``make lab`` starts JupyterLab with
(:data:`SETTINGS`, under ``.jupyter/lab/user-settings``), written only where absent: the widget
manager saves widget state with the notebook, so a saved chapter shows its sliders when it is
opened again.

Usage: ``python -m sbrlib.course.workspace _build/student workspace``
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

#: inside the workspace: what it received, chapter file name -> SHA-256 of the file's bytes
RECORD = Path(".course") / "received.json"
#: inside the workspace: the folder JupyterLab reads its user settings from
SETTINGS_DIR = Path(".jupyter") / "lab" / "user-settings"
#: the settings shipped, by file under SETTINGS_DIR
SETTINGS = {
    "@jupyter-widgets/jupyterlab-manager/plugin.jupyterlab-settings": {"saveState": True},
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
        path = workspace / SETTINGS_DIR / name
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value, indent=2) + "\n")
            said.append(f"added {path}")
    record_path.parent.mkdir(exist_ok=True)
    record_path.write_text(json.dumps(received, indent=1, sort_keys=True) + "\n")
    return said


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("edition", type=Path, help="folder of the student edition")
    parser.add_argument("workspace", type=Path, help="the student's workspace folder")
    args = parser.parse_args(argv)
    said = update_workspace(args.edition, args.workspace)
    print("\n".join(said) if said else f"{args.workspace} is up to date")


if __name__ == "__main__":
    main()
