"""Executing notebooks: nbclient's results, and a kernel that dies reported with its cell, its end
and its last output.

The kernels run without pytest's PYTEST_CURRENT_TEST in their environment: with it, ipykernel
leaves the process's output alone, as it never does in the book build or a benchmark.
"""

import json
import pickle
import sys

import pytest
from nbclient.exceptions import CellExecutionError
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from sbrlib.course.maintainer.execution import KernelDied, execute, process_ending


def notebook(*sources: str):
    """A title, then one code cell per source, for the python3 kernel."""
    return new_notebook(
        cells=[new_markdown_cell("# A chapter"), *map(new_code_cell, sources)],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}})


@pytest.fixture(autouse=True)
def kernels_as_outside_pytest(monkeypatch):
    monkeypatch.delenv("PYTEST_CURRENT_TEST", raising=False)


def test_a_notebook_runs_as_nbclient_runs_it(tmp_path):
    (tmp_path / "data.txt").write_text("from the working folder")
    nb = notebook("x = 6 * 7", "print(x)", "print(open('data.txt').read())")
    assert execute(nb, cwd=str(tmp_path), timeout=60) is nb
    assert [cell.execution_count for cell in nb.cells[1:]] == [1, 2, 3]
    assert nb.cells[2].outputs[0].text == "42\n"
    assert nb.cells[3].outputs[0].text == "from the working folder\n"


def test_the_kernel_talks_over_unix_sockets_not_tcp_ports():
    # no port for kernels started side by side to race for ("Address already in use")
    nb = notebook("import json, ipykernel.connect\n"
                  "print(json.load(open(ipykernel.connect.get_connection_file()))['transport'])")
    execute(nb, timeout=60)
    assert nb.cells[1].outputs[0].text == "ipc\n"


def test_a_failing_cell_raises_what_nbclient_raises():
    with pytest.raises(CellExecutionError, match="ZeroDivisionError") as raised:
        execute(notebook("1 / 0"), timeout=60)
    assert not isinstance(raised.value, KernelDied)


def test_an_aborted_kernel_is_reported_with_its_cell_and_last_output():
    # a cell prints, then a C library writes to the process's stderr and aborts (as Chipmunk does)
    dying = ("import os, time\nprint('episode 7 of 20', flush=True)\ntime.sleep(0.5)\n"
             "os.write(2, b'Aborting due to a C error\\n')\nos.abort()")
    with pytest.raises(KernelDied) as raised:
        execute(notebook("x = 1", dying, "y = 2"), name="chapter.ipynb", timeout=60)
    died = raised.value
    assert (died.notebook, died.cell, died.source, died.ended) == (
        "chapter.ipynb", 2, dying, "killed by SIGABRT")
    assert died.last_output.index("episode 7 of 20") < died.last_output.index(
        "Aborting due to a C error")  # the cell's output, then the process's own
    assert str(died).startswith(
        "the kernel died (killed by SIGABRT) while running code cell 2 of chapter.ipynb, which "
        "begins:\n    import os, time\n    print('episode 7 of 20', flush=True)\n"
        "    time.sleep(0.5)\nthe kernel's last output:\n")
    assert isinstance(died, CellExecutionError)  # reported wherever a failing cell is
    again = pickle.loads(pickle.dumps(died))
    assert (type(again), str(again)) == (KernelDied, str(died))


def test_a_kernel_that_exits_is_reported_with_its_exit_status():
    with pytest.raises(KernelDied, match=r"\(exit status 3\) while running code cell 1 of the "):
        execute(notebook("import os\nos._exit(3)"), timeout=60)


def test_a_kernel_that_dies_as_it_starts_is_reported(tmp_path, monkeypatch):
    # a kernel whose process writes its last words and aborts before it answers
    spec = tmp_path / "kernels" / "dying"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-c", "import os; os.write(2, b'cannot start\\n'); os.abort()",
                 "{connection_file}"],
        "display_name": "dies at start", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    with pytest.raises(KernelDied) as raised:
        execute(notebook("x = 1"), name="chapter.ipynb", kernel_name="dying", timeout=60,
                startup_timeout=60)
    assert (raised.value.cell, raised.value.ended) == (0, "killed by SIGABRT")
    assert str(raised.value) == ("the kernel died (killed by SIGABRT) before chapter.ipynb ran a "
                                 "cell\nthe kernel's last output:\ncannot start")


@pytest.mark.parametrize("status, said", [
    (-6, "killed by SIGABRT"), (-11, "killed by SIGSEGV"), (-9, "killed by SIGKILL"),
    (1, "exit status 1"), (0, "exit status 0"), (None, "its exit status unknown"),
    (-200, "killed by signal 200")])
def test_how_a_process_ended(status, said):
    assert process_ending(status) == said
