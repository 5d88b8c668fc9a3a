"""The sandbox a submitted notebook runs in when a class is graded, and its limits.

Grading runs as root, and runs each notebook (the process that executes it and its kernel):

- **in a root of its own** (Debian's bubblewrap, ``bwrap``) that holds, read-only, only what the
  kernel needs: the system's ``/usr`` and ``/etc`` (and ``/bin``, ``/lib``, ... as links or
  folders, as the host has them), ``/sys``, the Python installation and sbrlib; fresh ``/proc``
  and ``/dev``; a fresh ``/tmp`` and ``/dev/shm`` of :attr:`Limits.tmp_bytes` each. Nothing else
  of the host is there: no home folder, no submission, no solution edition, no grades. It has
  no network, and process, IPC and host-name namespaces of its own;
- **as the unprivileged user nobody, with no capability** (``setpriv``: user and group changed,
  supplementary groups cleared, empty bounding and inheritable sets, and no_new_privs, so that
  no set-user-ID program can raise them again);
- **in a cgroup of its own** (:class:`Cgroup`, cgroup v1 or v2): at most
  :attr:`Limits.memory_bytes` of memory, no swap, and :attr:`Limits.processes` tasks (threads
  count); what hit a limit is reported;
- with only the environment variables the kernel needs (:func:`environment`).

When the notebook's first process ends, every process of the sandbox ends with it (the PID
namespace dies with it), and :meth:`Cgroup.close` kills whatever is left and removes the cgroup.
"""

from __future__ import annotations

import itertools
import os
import pwd
import shlex
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sbrlib.core.validation import require_count, require_number

#: inside the sandbox: the notebook's working folder, on the sandbox's own /tmp
WORK = Path("/tmp/submission")
#: the folders of the system the sandbox holds read-only, where the host has them
SYSTEM = ("/usr", "/etc", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32", "/sys")
GIB = 2**30


@dataclass(frozen=True)
class Limits:
    """What one notebook may use.

    Attributes:
        memory_bytes: memory, every process of the notebook together (no swap).
        processes: processes and threads, together.
        tmp_bytes: the size of each of its fresh /tmp and /dev/shm.
    """

    memory_bytes: int = 4 * GIB
    processes: int = 256
    tmp_bytes: int = GIB // 2

    def __post_init__(self):
        require_number("memory limit (bytes)", self.memory_bytes, 64 * 2**20)
        require_count("process limit", self.processes, 16)
        require_number("temporary folder size (bytes)", self.tmp_bytes, 2**20)

    @classmethod
    def of(cls, memory_gib: float, processes: int) -> Limits:
        """Limits of ``memory_gib`` GiB and ``processes`` tasks (temporary folders as default)."""
        memory = require_number("memory limit (GiB)", memory_gib, 1 / 16)
        return cls(int(memory * GIB), processes)

    @property
    def memory(self) -> str:
        """The memory limit in words: "4 GiB"."""
        return f"{self.memory_bytes / GIB:g} GiB"


def _nobody() -> tuple[int, int]:
    try:
        entry = pwd.getpwnam("nobody")
    except KeyError:
        return 65534, 65534
    return entry.pw_uid, entry.pw_gid


def _course_folders() -> list[Path]:
    """The Python installation and sbrlib, outside the system's folders."""
    import sbrlib

    folders = {Path(p).resolve() for p in (sys.base_prefix, sys.prefix)}
    folders.add(Path(sbrlib.__file__).resolve().parent)
    outside = [f for f in folders if not any(f.is_relative_to(s) for s in SYSTEM)]
    return sorted(f for f in outside if not any(f != o and f.is_relative_to(o) for o in outside))


def sandbox_command(limits: Limits) -> list[str]:
    """The command line that runs a command (appended to it) in the sandbox, as nobody, with
    :func:`environment` alone (see the module's docstring), working in ``/tmp``."""
    command = ["bwrap", "--unshare-net", "--unshare-pid", "--unshare-ipc", "--unshare-uts",
               "--unshare-cgroup-try", "--die-with-parent", "--new-session", "--clearenv"]
    for folder in SYSTEM:
        if os.path.islink(folder):
            command += ["--symlink", os.readlink(folder), folder]
        elif os.path.isdir(folder):
            command += ["--ro-bind", folder, folder]
    command += ["--proc", "/proc", "--dev", "/dev"]
    for folder in ("/dev/shm", "/tmp"):
        command += ["--perms", "1777", "--size", str(limits.tmp_bytes), "--tmpfs", folder]
    made = set()
    for folder in _course_folders():
        for parent in reversed(folder.parents[:-1]):  # from the top down, / itself left out
            if parent not in made:
                command += ["--perms", "0755", "--dir", str(parent)]
                made.add(parent)
        command += ["--ro-bind", str(folder), str(folder)]
    for name, value in environment().items():
        command += ["--setenv", name, value]
    uid, gid = _nobody()
    return command + ["--chdir", "/tmp", "--", "setpriv", f"--reuid={uid}", f"--regid={gid}",
                      "--clear-groups", "--inh-caps=-all", "--bounding-set=-all",
                      "--no-new-privs", "--"]


def environment() -> dict[str, str]:
    """The environment a sandboxed notebook gets: where its programs are, its home and
    temporary folders (:data:`WORK`, ``/tmp``) and the settings its libraries write there."""
    return {"PATH": f"{Path(sys.prefix) / 'bin'}:/usr/bin:/bin", "HOME": str(WORK),
            "TMPDIR": "/tmp", "LANG": "C.UTF-8", "MPLCONFIGDIR": str(WORK / ".matplotlib"),
            "IPYTHONDIR": str(WORK / ".ipython"), "XDG_CACHE_HOME": str(WORK / ".cache"),
            "JUPYTER_PLATFORM_DIRS": "1",
            "JUPYTER_RUNTIME_DIR": str(WORK / ".jupyter-runtime"),
            "PYTHONDONTWRITEBYTECODE": "1"}


# --- the cgroup ---------------------------------------------------------------------------------
_NAMES = itertools.count()


def _cgroup_mounts() -> dict[str, Path]:
    """Where this process's cgroups are: ``{"memory": folder, "pids": folder}`` under cgroup v1
    (one hierarchy a controller), or ``{"v2": folder}`` under cgroup v2 where its root holds both
    controllers; empty if neither."""
    own = {}
    for line in Path("/proc/self/cgroup").read_text().splitlines():
        _, controllers, path = line.split(":", 2)
        for controller in controllers.split(",") if controllers else ["v2"]:
            own[controller] = path.lstrip("/")
    v1, v2 = {}, None
    for line in Path("/proc/self/mountinfo").read_text().splitlines():
        fields = line.split()
        mount_point, kind = fields[4], fields[fields.index("-") + 1]
        options = fields[-1].split(",")
        if kind == "cgroup":
            for controller in ("memory", "pids"):
                if controller in options and controller in own:
                    v1[controller] = Path(mount_point) / own[controller]
        elif kind == "cgroup2" and v2 is None:
            v2 = Path(mount_point)
    if len(v1) == 2:
        return v1
    if v2 is not None and {"memory", "pids"} <= set(
            (v2 / "cgroup.controllers").read_text().split()):
        return {"v2": v2}
    return {}


class Cgroup:
    """A cgroup of its own for one notebook, with :class:`Limits`' memory and process limits.

    Raises:
        OSError: it cannot be made here (not root, or no cgroup holds the memory and pids
            controllers).
    """

    def __init__(self, limits: Limits):
        self.limits = limits
        mounts = _cgroup_mounts()
        if not mounts:
            raise OSError("no cgroup here holds the memory and pids controllers")
        name = f"sbrlib-grading-{os.getpid()}-{next(_NAMES)}"
        if "v2" in mounts:
            parent = mounts["v2"] / "sbrlib-grading"
            parent.mkdir(exist_ok=True)
            for folder in (mounts["v2"], parent):
                if not {"memory", "pids"} <= set(
                        (folder / "cgroup.subtree_control").read_text().split()):
                    (folder / "cgroup.subtree_control").write_text("+memory +pids")
            self.folders = {"v2": parent / name}
        else:
            self.folders = {controller: folder / name for controller, folder in mounts.items()}
        for folder in self.folders.values():
            folder.mkdir()
        memory = self.folders.get("memory", self.folders.get("v2"))
        pids = self.folders.get("pids", memory)
        self._memory, self._pids = memory, pids
        if "v2" in self.folders:
            self._write(memory / "memory.max", limits.memory_bytes)
            self._write(memory / "memory.swap.max", 0, optional=True)
        else:
            self._write(memory / "memory.limit_in_bytes", limits.memory_bytes)
            self._write(memory / "memory.memsw.limit_in_bytes", limits.memory_bytes,
                        optional=True)
        self._write(pids / "pids.max", limits.processes)

    @staticmethod
    def _write(path: Path, value: int, optional: bool = False) -> None:
        if optional and not path.exists():
            return
        path.write_text(str(value))

    def command(self, command: list[str]) -> list[str]:
        """``command``, run in this cgroup: a shell moves itself into it, then becomes
        ``command``, so that every process ``command`` starts is in it from its start."""
        procs = " ".join(shlex.quote(str(folder / "cgroup.procs"))
                         for folder in self.folders.values())
        return ["/bin/sh", "-c", f'for f in {procs}; do echo $$ > "$f" || exit 125; done; '
                'exec "$@"', "sh", *command]

    def _count(self, path: Path, key: str) -> int:
        try:
            for line in path.read_text().splitlines():
                name, _, value = line.partition(" ")
                if name == key:
                    return int(value)
        except OSError:
            pass
        return 0

    def hit(self) -> list[str]:
        """The limits the notebook hit, in words ("memory limit 4 GiB", "process limit 256")."""
        events = "memory.events" if "v2" in self.folders else "memory.oom_control"
        found = []
        if self._count(self._memory / events, "oom_kill"):
            found.append(f"memory limit {self.limits.memory}")
        if self._count(self._pids / "pids.events", "max"):
            found.append(f"process limit {self.limits.processes}")
        return found

    def peak(self) -> tuple[int, int]:
        """The most memory (bytes) and tasks the notebook used at once (0 where the kernel
        keeps no record)."""
        memory = ("memory.peak" if "v2" in self.folders else "memory.max_usage_in_bytes")
        found = []
        for path in (self._memory / memory, self._pids / "pids.peak"):
            try:
                found.append(int(path.read_text().split()[0]))
            except (OSError, ValueError, IndexError):
                found.append(0)
        return found[0], found[1]

    def processes(self) -> list[int]:
        """The processes in it now."""
        found = set()
        for folder in self.folders.values():
            try:
                found |= {int(p) for p in (folder / "cgroup.procs").read_text().split()}
            except OSError:
                pass
        return sorted(found)

    def close(self, wait: float = 10.0) -> None:
        """Kill every process still in it and remove it."""
        deadline = time.monotonic() + wait
        while (alive := self.processes()) and time.monotonic() < deadline:
            for pid in alive:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            time.sleep(0.05)
        for folder in self.folders.values():
            try:
                folder.rmdir()
            except OSError:
                pass


def require_sandbox(limits: Limits = Limits()) -> None:
    """Raise SystemExit saying what is missing when a notebook cannot be sandboxed here."""
    if os.geteuid() != 0:
        raise SystemExit("grading runs every notebook as the user nobody in a cgroup of its own, "
                         "which needs root: sudo make grade ... (python -m sbrlib.grade --self "
                         "NOTEBOOK previews one notebook's verdicts without it)")
    for program, package in (("bwrap", "bubblewrap"), ("setpriv", "util-linux")):
        if shutil.which(program) is None:
            raise SystemExit(f"grading runs every notebook in a sandbox that needs {program}, "
                             f"which is not installed: apt-get install {package}")
    try:
        cgroup = Cgroup(limits)
    except OSError as error:
        raise SystemExit(f"grading cannot make a cgroup to cap a notebook's memory and "
                         f"processes: {error}") from None
    try:
        tried = subprocess.run(cgroup.command([*sandbox_command(limits), "true"]),
                               capture_output=True, text=True, env={"PATH": os.defpath})
    finally:
        cgroup.close()
    if tried.returncode != 0:
        raise SystemExit(f"bubblewrap cannot make a sandbox here: {tried.stderr.strip()}")

