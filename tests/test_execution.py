"""Executing notebooks: nbclient's results, and a kernel that dies reported with its cell, its end
and its last output."""

import pickle

import pytest
from nbclient.exceptions import CellExecutionError
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from sbrlib.execution import KernelDied, _ending, execute


def notebook(*sources: str):
    """A title, then one code cell per source, for the python3 kernel."""
    return new_notebook(
        cells=[new_markdown_cell("# A chapter"), *map(new_code_cell, sources)],
        metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}})


def test_a_notebook_runs_as_nbclient_runs_it(tmp_path):
    (tmp_path / "data.txt").write_text("from the working folder")
    nb = notebook("x = 6 * 7", "print(x)", "print(open('data.txt').read())")
    assert execute(nb, cwd=str(tmp_path), timeout=60) is nb
    assert [cell.execution_count for cell in nb.cells[1:]] == [1, 2, 3]
    assert nb.cells[2].outputs[0].text == "42\n"
    assert nb.cells[3].outputs[0].text == "from the working folder\n"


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


def test_a_kernel_that_dies_before_a_cell_is_said_so():
    died = KernelDied("chapter.ipynb", 0, "", "killed by SIGKILL", "")
    assert str(died) == ("the kernel died (killed by SIGKILL) before chapter.ipynb ran a cell\n"
                         "the kernel's last output:\n(none)")


@pytest.mark.parametrize("status, said", [
    (-6, "killed by SIGABRT"), (-11, "killed by SIGSEGV"), (-9, "killed by SIGKILL"),
    (1, "exit status 1"), (0, "exit status 0"), (None, "no exit status"),
    (-200, "killed by signal 200")])
def test_how_a_process_ended(status, said):
    assert _ending(status) == said
