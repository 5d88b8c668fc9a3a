"""Executing a notebook in a fresh kernel, with a kernel that dies reported as such.

:func:`execute` is ``nbclient.execute`` (the same arguments and result) for the notebooks the
course runs: the book build (``book/_ext/execution.py``), ``benchmarks/kernel_survival.py`` and
grading. Where nbclient says only ``DeadKernelError: Kernel died`` (or, for a kernel that dies
as it starts, "Kernel died before replying to kernel_info"), it raises :class:`KernelDied`, which
names the notebook, the code cell that was running and how the kernel process ended, and quotes
the kernel's last output: what the cell had printed, and the last lines the process wrote to its
own standard output and error. Those are where a C library's last words go (Chipmunk's "Aborting
due to Chipmunk error: ..."). ipykernel would forward them to the cell through a thread, which a
process that aborts outruns; so the kernel runs with that forwarding off
(``--IPKernelApp.capture_fd_output=False``), and the process's own output goes to a file that is
quoted if the kernel dies and dropped if it does not. What Python code prints reaches the cells
as usual.
"""

from __future__ import annotations

import atexit
import os
import signal
import tempfile

from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, DeadKernelError
from nbformat import NotebookNode

#: how many of the last lines of the kernel's output a KernelDied quotes, of each kind
LAST_LINES = 20
#: the kernel's own stdout and stderr go straight to the process's, not through ipykernel's thread
PROCESS_OUTPUT = "--IPKernelApp.capture_fd_output=False"


class KernelDied(CellExecutionError):
    """The kernel process died while it ran a code cell.

    A ``CellExecutionError``, as nbclient raises for a cell that fails, so that whatever reports
    failing cells (jupyter-cache, and so the book build) reports this one too, with the report
    below as its message.

    Attributes:
        notebook: the notebook's name, as given to :func:`execute`.
        cell: the running cell's number among the notebook's code cells, from 1 (0: the kernel
            died before its first cell). The kernel may have died in a thread that an earlier
            cell started: nbclient finds it dead while it waits for this cell.
        source: the running cell's source.
        ended: how the process ended: "killed by SIGABRT", "exit status 1", ...
        last_output: the cell's printed output, then the kernel process's own last lines.
    """

    def __init__(self, notebook: str, cell: int, source: str, ended: str, last_output: str):
        self.notebook, self.cell, self.source = notebook, cell, source
        self.ended, self.last_output = ended, last_output
        first_lines = "".join(f"\n    {line}" for line in source.splitlines()[:3])
        running = (f"while running code cell {cell} of {notebook}, which begins:{first_lines}"
                   if cell else f"before {notebook} ran a cell")
        report = (f"the kernel died ({ended}) {running}\n"
                  f"the kernel's last output:\n{last_output or '(none)'}")
        super().__init__(report, "KernelDied", f"code cell {cell} of {notebook}: {ended}")

    def __reduce__(self):
        return type(self), (self.notebook, self.cell, self.source, self.ended, self.last_output)


def execute(nb: NotebookNode, cwd: str | None = None, km=None, *, name: str = "the notebook",
            **client_options) -> NotebookNode:
    """Execute every code cell of ``nb`` in place in a new kernel, as ``nbclient.execute`` does.

    Args:
        nb: the notebook; its cells receive their outputs.
        cwd: the kernel's working folder (default: this process's).
        km: a kernel manager to use instead of a new one (its kernel's output is not captured).
        name: how :class:`KernelDied` names the notebook (its path, say).
        client_options: for ``nbclient.NotebookClient`` (``timeout``, ``allow_errors``,
            ``kernel_name``, ``extra_arguments``, ``on_cell_start``, ...), except
            ``resources``, which this sets.

    Returns:
        ``nb``, executed.

    Raises:
        KernelDied: the kernel process died, while running a cell or before the first.
        nbclient.exceptions.CellExecutionError: a cell raised (unless ``allow_errors``).
        nbclient.exceptions.CellTimeoutError: a cell ran longer than ``timeout`` seconds.
    """
    running = {}
    then = client_options.pop("on_cell_start", None)

    def note_start(cell, cell_index):  # nbclient's on_cell_start hook
        running["cell"], running["index"] = cell, cell_index
        if then is not None:
            then(cell=cell, cell_index=cell_index)

    resources = {"metadata": {"path": cwd}} if cwd is not None else {}
    arguments = [*client_options.pop("extra_arguments", []), PROCESS_OUTPUT]
    client = _Client(nb, resources=resources, km=km, on_cell_start=note_start,
                     extra_arguments=arguments, **client_options)
    with (tempfile.TemporaryDirectory(prefix="sbrlib-kernel-") as client.socket_folder,
          tempfile.TemporaryFile("w+", encoding="utf-8", errors="replace") as kernel_output):
        try:
            return client.execute(stdout=kernel_output, stderr=kernel_output)
        except RuntimeError as error:
            # a DeadKernelError, or jupyter_client's "Kernel died before replying to kernel_info"
            if not (isinstance(error, DeadKernelError) or "Kernel died" in str(error)):
                raise
            # nbclient, when a kernel dies as it starts, leaves a clean-up for the interpreter's
            # exit that fails there ("Exception ignored in atexit callback"): the kernel is gone
            atexit.unregister(client._cleanup_kernel)
            status = client.exit_status()
            kernel_output.seek(0)
            process_lines = kernel_output.read().splitlines()[-LAST_LINES:]
    cell, index = running.get("cell"), running.get("index", -1)
    number = sum(c.cell_type == "code" for c in nb.cells[:index + 1])
    printed = "".join(_text(output) for output in cell.outputs).splitlines() if cell else []
    last_output = "\n".join(printed[-LAST_LINES:] + process_lines)
    raise KernelDied(name, number, cell.source if cell else "", process_ending(status), last_output)


class _Client(NotebookClient):
    """A ``NotebookClient`` that keeps its kernel's process, to tell how it ended, and talks to a
    kernel of its own over Unix sockets in :attr:`socket_folder` (where there are such sockets)
    instead of TCP ports: jupyter_client picks a port that is free when it looks, and kernels
    started side by side, as the book build starts them, once took the same one ("Address
    already in use").
    """

    process = None  # the kernel's subprocess.Popen, once started (a local kernel only)
    socket_folder = None  # a folder of this client's own for the sockets

    def create_kernel_manager(self):
        km = super().create_kernel_manager()
        if os.name == "posix":
            km.transport, km.ip = "ipc", os.path.join(self.socket_folder, "kernel")
        return km

    async def async_start_new_kernel(self, **kwargs) -> None:
        await super().async_start_new_kernel(**kwargs)
        self.process = getattr(self.km.provisioner, "process", None)

    def exit_status(self) -> int | None:
        """The kernel process's exit status (negative: the signal), or None while it runs."""
        return None if self.process is None else self.process.poll()


def _text(output) -> str:
    """What an output shows as text: a stream's text, an error's name and value."""
    if output.output_type == "stream":
        return output.text
    if output.output_type == "error":
        return f"{output.ename}: {output.evalue}\n"
    return ""


def process_ending(status: int | None) -> str:
    """How a process with this exit status ended, in words ("killed by SIGABRT", "exit status
    1"), from ``subprocess.Popen.returncode`` (negative: the signal; None: unknown)."""
    if status is None:
        return "its exit status unknown"
    if status < 0:
        try:
            return f"killed by {signal.Signals(-status).name}"
        except ValueError:
            return f"killed by signal {-status}"
    return f"exit status {status}"
