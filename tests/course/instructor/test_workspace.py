"""A student's workspace: copied once, never overwritten, updates delivered beside the work."""

import importlib
import json
import subprocess
import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_markdown_cell, new_notebook

from sbrlib.course.instructor.student_edition import (
    ANSWER_PROMPT,
    answer_cell,
    write_student_edition,
)
from sbrlib.course.instructor.widget_state import keep_widget_state
from sbrlib.course.instructor.workspace import (
    CONFIG_DIR,
    RECORD,
    SETTINGS,
    SETTINGS_DIR,
    main,
    update_workspace,
)
from sbrlib.course.maintainer.chapters import chapter_notebooks


def _chapter(folder, text):
    notebook = new_notebook(cells=[new_markdown_cell(f"# Chapter\n\n{text}"), answer_cell(1)])
    folder.mkdir(exist_ok=True)
    nbformat.write(notebook, folder / "03_pid_expert.ipynb")


def test_a_written_answer_survives_an_update_of_its_chapter(tmp_path):
    edition, workspace = tmp_path / "edition", tmp_path / "workspace"
    _chapter(edition, "first version")
    assert update_workspace(edition, workspace)[0] == f"added {workspace / '03_pid_expert.ipynb'}"
    mine = workspace / "03_pid_expert.ipynb"
    notebook = nbformat.read(mine, as_version=4)
    notebook.cells[1].source = ANSWER_PROMPT + "\n\nThe I term supplies the acceleration."
    nbformat.write(notebook, mine)
    written = mine.read_bytes()

    assert update_workspace(edition, workspace) == []  # nothing changed: nothing written
    _chapter(edition, "second version")  # the course updates the chapter
    said = update_workspace(edition, workspace)
    update = workspace / "03_pid_expert (updated).ipynb"
    assert said == [f"03_pid_expert has changed: its new version is {update}; your "
                    "03_pid_expert.ipynb is as you left it"]
    assert mine.read_bytes() == written
    assert "second version" in update.read_text()
    assert update_workspace(edition, workspace) == []  # delivered once

    _chapter(edition, "third version")
    update_workspace(edition, workspace)
    assert "second version" in update.read_text()  # an earlier update is not replaced either
    assert "third version" in (workspace / "03_pid_expert (updated 2).ipynb").read_text()
    assert mine.read_bytes() == written


def test_a_deleted_chapter_comes_back_and_settings_are_written_once(tmp_path):
    edition, workspace = tmp_path / "edition", tmp_path / "workspace"
    _chapter(edition, "first version")
    update_workspace(edition, workspace)
    assert all(json.loads((workspace / name).read_text()) == value
               for name, value in SETTINGS.items())
    settings = workspace / SETTINGS_DIR / "@jupyter-widgets/jupyterlab-manager" / (
        "plugin.jupyterlab-settings")
    assert json.loads(settings.read_text()) == {"saveState": True}
    settings.write_text('{"saveState": true, "mine": 1}')  # a student's own setting stays
    (workspace / "03_pid_expert.ipynb").unlink()
    assert update_workspace(edition, workspace) == [f"added {workspace / '03_pid_expert.ipynb'}"]
    assert settings.read_text() == '{"saveState": true, "mine": 1}'
    assert list(json.loads((workspace / RECORD).read_text())) == ["03_pid_expert.ipynb"]


def test_a_rebuilt_edition_of_unchanged_chapters_delivers_nothing(tmp_path):
    (tmp_path / "course").mkdir()
    for path in chapter_notebooks():
        if path.name in ("01_discounted_rewards.ipynb", "04_imitation_learning.ipynb"):
            (tmp_path / "course" / path.name).write_bytes(path.read_bytes())
    write_student_edition(tmp_path / "course", tmp_path / "edition")
    said = update_workspace(tmp_path / "edition", tmp_path / "workspace")
    assert len(said) == 2 + len(SETTINGS)  # the chapters and the configuration
    write_student_edition(tmp_path / "course", tmp_path / "edition")  # make student, again
    assert update_workspace(tmp_path / "edition", tmp_path / "workspace") == []


def _then(edition: Path, workspace: Path, script: str, *arguments,
          timeout: float) -> tuple[subprocess.Popen, str]:
    """``python -m sbrlib.course.instructor.workspace EDITION WORKSPACE --then python -c SCRIPT
    ARGUMENTS...`` run to its end within ``timeout`` seconds: its process (its PID, its return
    code) and what it printed."""
    wrapper = subprocess.Popen(
        [sys.executable, "-m", "sbrlib.course.instructor.workspace", str(edition), str(workspace),
         "--then", sys.executable, "-c", script, *map(str, arguments)],
        stdout=subprocess.PIPE, text=True)
    said, _ = wrapper.communicate(timeout=timeout)
    return wrapper, said


def test_then_runs_a_command_in_the_updated_workspace_with_its_settings(tmp_path):
    edition = tmp_path / "edition"
    edition.mkdir()
    (edition / "01_a.ipynb").write_text("{}")
    out = tmp_path / "seen.txt"
    script = ("import os, pathlib, sys; pathlib.Path(sys.argv[1]).write_text("
              "f'{os.getpid()}|' + os.environ['JUPYTERLAB_SETTINGS_DIR'] + '|' + "
              "' '.join(sys.argv[2:]))")
    wrapper, said = _then(edition, tmp_path / "ws", script, out, "--port=8890", "--debug",
                          timeout=60)
    assert wrapper.returncode == 0 and (tmp_path / "ws" / "01_a.ipynb").exists()
    assert "added" in said
    pid, settings, arguments = out.read_text().split("|")
    assert int(pid) == wrapper.pid  # the command took the process's place: a hub's signals reach it
    assert settings == str((tmp_path / "ws" / SETTINGS_DIR).resolve())
    assert arguments == "--port=8890 --debug"  # what follows --then reaches the command


def test_the_help_describes_the_command_in_a_whole_sentence(help_description):
    assert help_description(main) == (
        "A student's workspace: the student edition, copied once, never overwritten.")


def test_a_workspace_made_before_the_server_configuration_shipped_starts_with_it(tmp_path):
    edition, workspace = tmp_path / "edition", tmp_path / "workspace"
    _chapter(edition, "first version")
    update_workspace(edition, workspace)
    server_config = workspace / CONFIG_DIR / "jupyter_server_config.json"
    server_config.unlink()  # as a workspace made before it shipped holds it
    out = tmp_path / "seen.txt"
    script = ("import pathlib, sys; from jupyter_server.serverapp import ServerApp; "
              "app = ServerApp(); app.load_config_file(); "
              "pathlib.Path(sys.argv[1]).write_text(app.config.ContentsManager.pre_save_hook)")
    wrapper, said = _then(edition, workspace, script, out, timeout=120)
    assert wrapper.returncode == 0 and f"added {server_config}" in said
    hook = out.read_text()  # what a Jupyter server started so runs on every save
    module, _, name = hook.rpartition(".")
    assert getattr(importlib.import_module(module), name) is keep_widget_state
