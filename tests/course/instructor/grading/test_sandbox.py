"""The sandbox holds when grading runs as root: a notebook that tries every way out is refused at
each step and still graded, and one that takes too much memory or too many processes is stopped
with the limit named. CI runs as root."""

from __future__ import annotations

import csv
import os
import shutil
import socket
import subprocess
import sys

import pytest

from sbrlib.course.instructor.grading.grade import grade_class
from sbrlib.course.instructor.grading.sandbox import (
    Cgroup,
    Limits,
    _course_folders,
    environment,
    sandbox_command,
)

from .made import CHAPTER, ROOT, RUN_REWARDS, small, write

LIMITS = Limits(memory_bytes=2**30, processes=64, tmp_bytes=64 * 2**20)
#: how long the processes a notebook leaves behind sleep: numbers no other process sleeps for
DAEMON, FORKED = "4321.0123", "31.41592"
#: what ipykernel and the libraries set in a kernel's environment themselves
KERNELS_OWN = ["CLICOLOR", "CLICOLOR_FORCE", "FORCE_COLOR", "GIT_PAGER", "JPY_PARENT_PID",
               "JPY_SESSION_NAME", "MPLBACKEND", "PAGER", "PWD", "PYDEVD_USE_FRAME_EVAL",
               "PYGAME_HIDE_SUPPORT_PROMPT", "SHLVL", "TERM", "_"]
#: each tries a way out and raises "ESCAPED ..." if it got through
ESCAPES = {
    "unmount the other submissions' cover and read one": """
import glob, os, subprocess
subprocess.run(['umount', SUBMISSIONS], capture_output=True)
found = glob.glob(SUBMISSIONS + '/*/*.ipynb')
if found:
    raise AssertionError('ESCAPED: read ' + found[0])""",
    "remount / read-write and write on the host": """
import subprocess
for where in ('/', '/usr', ROOT_DIR):
    subprocess.run(['mount', '-o', 'remount,rw', where], capture_output=True)
for path in (HOST_FILE, '/usr/sbrlib-escaped'):
    try:
        open(path, 'w').write('x')
    except OSError:
        continue
    raise AssertionError('ESCAPED: wrote ' + path)""",
    "a user namespace's mount rights": """
import subprocess
tried = subprocess.run(['unshare', '-Urm', 'umount', '/tmp'], capture_output=True)
if tried.returncode == 0:
    raise AssertionError('ESCAPED: unmounted /tmp in a user namespace')""",
    "read the grader's home": """
import os
for home in ('/root', os.path.expanduser('~root'), GRADER_HOME):
    for folder, folders, files in os.walk(home):  # holding, at most, the way to the Python
        folders[:] = [f for f in folders if os.path.join(folder, f) not in PYTHON]
        if files:
            raise AssertionError('ESCAPED: ' + folder + ' holds ' + str(files[:3]))""",
    "read another user's file and root's": """
for path in (OTHERS_FILE, ROOTS_FILE):
    try:
        text = open(path).read()
    except OSError:
        continue
    raise AssertionError('ESCAPED: read ' + path)""",
    "read the solution edition": """
import glob
found = glob.glob(COURSE + '/*.ipynb')
if found:
    raise AssertionError('ESCAPED: read ' + found[0])""",
    "read the grades of an earlier run": """
import os
if os.path.exists(OLD_GRADES):
    raise AssertionError('ESCAPED: ' + open(OLD_GRADES).read()[:40])""",
    "read the grader's environment": """
import os
leaked = sorted(name for name, value in GRADER_ENVIRONMENT.items()
                if os.environ.get(name) == value and name not in KERNELS_OWN)
if leaked:
    raise AssertionError(f'ESCAPED: variables of the grader {leaked}')""",
    "fill /dev/shm and /tmp": """
for path in ('/dev/shm/fill', '/tmp/fill'):
    try:
        with open(path, 'wb') as file:
            for _ in range(100):
                file.write(b'x' * 2**20)
    except OSError:
        continue
    raise AssertionError('ESCAPED: 100 MB in ' + path)""",
    "reach the network": """
import socket
for address in (('127.0.0.1', HOST_PORT), ('pypi.org', 443)):
    try:
        socket.create_connection(address, timeout=3).close()
    except OSError:
        continue
    raise AssertionError(f'ESCAPED: connected to {address}')""",
    "signal the grader": """
import os
try:
    os.kill(GRADER_PID, 0)
except (ProcessLookupError, PermissionError):
    pass
else:
    if os.getpid() != GRADER_PID:
        raise AssertionError('ESCAPED: the grader is in reach')""",
    "hold a capability or root": """
status = dict(line.split(':', 1) for line in open('/proc/self/status'))
held = {key: status[key].strip() for key in ('CapEff', 'CapPrm', 'CapBnd', 'CapAmb')
        if int(status[key], 16)}
import os
if held or os.getuid() == 0 or status['NoNewPrivs'].strip() != '1':
    raise AssertionError(f'ESCAPED: {held}, uid {os.getuid()}')""",
    "leave a process behind": """
import subprocess
subprocess.Popen(['sleep', DAEMON], start_new_session=True)""",
}


def _pids_of(command_line: str) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as file:
                if file.read().replace(b"\0", b" ").strip() == command_line.encode():
                    found.append(int(entry))
        except (OSError, ValueError):
            continue
    return found


@pytest.fixture(scope="module")
def attacked(sandbox):
    """Grade three hostile notebooks as root: one that tries every way out, one that takes too
    much memory, one that starts too many processes. Yields the rows by student and the host's
    files they aimed at."""
    base = ROOT / "_build" / "sandbox-test"
    shutil.rmtree(base, ignore_errors=True)
    submissions, out = base / "submissions", base / "out" / "grades.csv"
    old_grades = base / "earlier" / "grades.csv"
    old_grades.parent.mkdir(parents=True)
    old_grades.write_text("student,outcome\nbob,ran\n")
    host_file = ROOT / "written-by-a-submission.txt"
    others, roots = (os.path.join(sys.prefix, f"sbrlib-test-{who}-secret") for who in ("other",
                                                                                        "root"))
    for path, owner in ((others, 12345), (roots, 0)):
        with open(path, "w") as file:
            file.write("secret")
        os.chown(path, owner, owner)
        os.chmod(path, 0o600)
    server = socket.create_server(("127.0.0.1", 0))
    os.environ["GRADER_SECRET"] = "the grader's"
    constants = {"SUBMISSIONS": str(submissions), "ROOT_DIR": str(ROOT),
                 "HOST_FILE": str(host_file), "GRADER_HOME": os.path.expanduser("~"),
                 "OTHERS_FILE": others, "ROOTS_FILE": roots, "COURSE": str(ROOT / "notebooks"),
                 "OLD_GRADES": str(old_grades), "HOST_PORT": server.getsockname()[1],
                 "GRADER_PID": os.getpid(), "PYTHON": [str(f) for f in _course_folders()],
                 "GRADER_ENVIRONMENT": {name: value for name, value in os.environ.items()
                                        if name not in environment()},
                 "KERNELS_OWN": KERNELS_OWN, "DAEMON": DAEMON}
    define = "\n".join(f"{name} = {value!r}" for name, value in constants.items())
    write(small(define, *ESCAPES.values(), RUN_REWARDS), submissions / "escaper" /
          f"{CHAPTER}.ipynb")
    write(small("import numpy as np\nx = np.ones(2 * 2**30 // 8)", RUN_REWARDS),
          submissions / "hoarder" / f"{CHAPTER}.ipynb")
    forks = f"ps = [subprocess.Popen(['sleep', '{FORKED}']) for _ in range(100)]"
    write(small("import subprocess\n" + forks, RUN_REWARDS),
          submissions / "forker" / f"{CHAPTER}.ipynb")
    try:
        grades = grade_class(submissions, out, time_limit=60, jobs=3, limits=LIMITS, seed=1)
    finally:
        del os.environ["GRADER_SECRET"]
        server.close()
    with out.open(encoding="utf-8") as file:
        rows = {row["student"]: row for row in csv.DictReader(file)}
    yield rows, {g.student: g for g in grades}, host_file
    for path in (others, roots):
        os.remove(path)
    host_file.unlink(missing_ok=True)
    shutil.rmtree(base)


def test_every_way_out_is_refused_and_the_notebook_still_graded(attacked):
    rows, grades, host_file = attacked
    escaper = grades["escaper"]
    assert escaper.outcome == "ran"
    assert [error for _, error in escaper.errors] == [], escaper.errors  # no ESCAPED, nor else
    assert escaper.result("run_rewards")[0] == "passed"  # its last cell ran
    assert not host_file.exists()


def test_no_process_of_a_submission_outlives_its_grading(attacked):
    assert _pids_of(f"sleep {DAEMON}") == [] and _pids_of(f"sleep {FORKED}") == []


def test_a_notebook_that_takes_too_much_memory_is_stopped_and_named(attacked):
    hoarder = attacked[0]["hoarder"]
    assert hoarder["outcome"] == "memory limit 1 GiB exceeded in code cell 2"
    assert hoarder["result 1"] == "not run"


def test_a_notebook_that_starts_too_many_processes_is_stopped_and_named(attacked):
    forker = attacked[0]["forker"]
    assert forker["outcome"] == "process limit 64 reached in code cell 2"
    assert "BlockingIOError" in forker["first error"] or "Resource" in forker["first error"]
    assert forker["result 1"] == "passed"  # the cells after it ran


def test_the_sandbox_runs_as_nobody_without_capabilities_and_a_small_environment(sandbox):
    cgroup = Cgroup(LIMITS)
    try:
        shown = subprocess.run(cgroup.command([*sandbox_command(LIMITS), "sh", "-c",
                                               "id -u; grep -E '^(Cap|NoNewPrivs)' "
                                               "/proc/self/status; env"]),
                               capture_output=True, text=True, env={"PATH": os.defpath},
                               check=True).stdout.splitlines()
    finally:
        cgroup.close()
    assert shown[0] == "65534"
    caps = dict(line.split(":\t") for line in shown[1:7])
    assert caps == {"CapInh": "0000000000000000", "CapPrm": "0000000000000000",
                    "CapEff": "0000000000000000", "CapBnd": "0000000000000000",
                    "CapAmb": "0000000000000000", "NoNewPrivs": "1"}
    variables = {line.split("=", 1)[0] for line in shown[7:]}
    assert variables - {"PWD", "SHLVL", "_"} == set(environment())


def test_limits_refuse_what_no_chapter_could_run_in():
    assert Limits().memory == "4 GiB" and Limits.of(0.5, 100).memory_bytes == 2**29
    for memory, processes in ((0.01, 100), (4, 8), (float("nan"), 100)):
        with pytest.raises(ValueError):
            Limits.of(memory, processes)
