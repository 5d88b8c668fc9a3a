"""A class of five on JupyterHub (``make hub-test``): ``hub/jupyterhub_config.py`` served on
127.0.0.1 with the dummy authenticator and the local-process spawner.

Five Unix accounts are made for the run (``sbr-student-1`` .. ``-5``, homes of mode 0700 in a
temporary folder), each logs in through the hub's login form and starts a server, which copies
the student edition into the student's home; Chapter 1 of that copy then runs in all five servers
at once through the Jupyter REST and kernel APIs, after one alone. No student reads or writes
another's files, through the hub or from a kernel, and the grading command finds every
student's chapters in the homes. Everything the test started (the hub, its
proxy, the students' servers and kernels) is stopped by PID, and the accounts deleted, also when
a step fails. It prints what it measured: the time to start five servers, Chapter 1 in five at
once against one alone, and the memory of a student's server and kernel.

Needs root (it makes accounts), JupyterHub (``hub/requirements.txt``) and configurable-http-proxy
on PATH (npm); ``make hub-test`` installs both.
"""

from __future__ import annotations

import asyncio
import http.cookiejar
import json
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
import uuid
from pathlib import Path

import pytest

from sbrlib.course.instructor.grading.submissions import course_chapters, find_submissions

ROOT = Path(__file__).resolve().parents[2]
EDITION = ROOT / "_build" / "student"
CHAPTER = "01_discounted_rewards.ipynb"
STUDENTS = [f"sbr-student-{number}" for number in range(1, 6)]

pytestmark = [pytest.mark.hub,
              pytest.mark.skipif(os.geteuid() != 0, reason="makes Unix accounts: needs root")]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class _NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args, **kwargs):
        return None


class Student:
    """One student's browser session with the hub: its cookies, then an API token of its own."""

    def __init__(self, name: str, hub: str):
        self.name, self.hub, self.token = name, hub, None
        self.cookies = http.cookiejar.CookieJar()
        self.opener = urllib.request.build_opener(urllib.request.HTTPCookieProcessor(self.cookies),
                                                  _NoRedirect())

    def log_in(self) -> None:
        """The login form, as a browser posts it; the hub's answer, a redirect to the student's
        server, is not followed (start_server starts it)."""
        self.opener.open(f"{self.hub}hub/login").read()
        xsrf = next(cookie.value for cookie in self.cookies if cookie.name == "_xsrf")
        form = urllib.parse.urlencode({"username": self.name, "password": "any",
                                       "_xsrf": xsrf}).encode()
        try:
            self.opener.open(f"{self.hub}hub/login", data=form)
            raise AssertionError(f"{self.name}: the login form did not log in")
        except urllib.error.HTTPError as answer:
            assert answer.code == 302 and "/hub/login" not in answer.headers["Location"], \
                f"{self.name}: login answered {answer.code} {answer.headers.get('Location')}"
        # a page of the logged-in session, which sets its XSRF cookie
        self.opener.open(f"{self.hub}hub/home").read()
        xsrf = next(cookie.value for cookie in self.cookies if cookie.name == "_xsrf")
        request = urllib.request.Request(
            f"{self.hub}hub/api/users/{self.name}/tokens", method="POST",
            data=json.dumps({"note": "hub test", "expires_in": 3600}).encode(),
            headers={"X-XSRFToken": xsrf, "Content-Type": "application/json"})
        self.token = json.load(self.opener.open(request))["token"]

    def api(self, path: str, method: str = "GET", body=None, token: str | None = None):
        """A request with this student's token (or another's); returns (status, JSON or None)."""
        request = urllib.request.Request(
            self.hub + path.lstrip("/"), method=method,
            data=None if body is None else json.dumps(body).encode(),
            headers={"Authorization": f"token {token or self.token}",
                     "Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=60) as response:
                text = response.read()
                return response.status, json.loads(text) if text else None
        except urllib.error.HTTPError as error:
            return error.code, None

    def start_server(self) -> None:
        status, _ = self.api(f"hub/api/users/{self.name}/server", "POST", {})
        assert status in (201, 202), f"{self.name}: starting the server answered {status}"

    def wait_ready(self, wait: float = 180) -> None:
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            _, user = self.api(f"hub/api/users/{self.name}")
            if user and user["servers"].get("", {}).get("ready"):
                return
            time.sleep(0.5)
        raise AssertionError(f"{self.name}'s server was not ready within {wait:.0f} s")


async def _run_notebook(student: Student, cells: list[str]) -> list[str]:
    """Every code cell in a new kernel of the student's server, through the REST API (a session)
    and the kernel's WebSocket; returns the errors (``ename: evalue``), and shuts the kernel."""
    from tornado.httpclient import HTTPRequest
    from tornado.websocket import websocket_connect

    loop = asyncio.get_running_loop()
    status, session = await loop.run_in_executor(None, lambda: student.api(
        f"user/{student.name}/api/sessions", "POST",
        {"path": CHAPTER, "type": "notebook", "kernel": {"name": "python3"}}))
    assert status == 201, f"{student.name}: no session ({status})"
    kernel = session["kernel"]["id"]
    url = (student.hub.replace("http", "ws") +
           f"user/{student.name}/api/kernels/{kernel}/channels")
    socket_ = await websocket_connect(HTTPRequest(
        url, headers={"Authorization": f"token {student.token}"}))
    errors, session_id = [], uuid.uuid4().hex
    try:
        for source in cells:
            msg_id = uuid.uuid4().hex
            await socket_.write_message(json.dumps({
                "header": {"msg_id": msg_id, "msg_type": "execute_request", "username": "",
                           "session": session_id, "version": "5.3"},
                "parent_header": {}, "metadata": {}, "channel": "shell", "buffers": [],
                "content": {"code": source, "silent": False, "store_history": True,
                            "user_expressions": {}, "allow_stdin": False,
                            "stop_on_error": True}}))
            while True:
                message = json.loads(await asyncio.wait_for(socket_.read_message(), 300))
                if message.get("parent_header", {}).get("msg_id") != msg_id:
                    continue
                if message["msg_type"] == "error":
                    errors.append(f"{message['content']['ename']}: "
                                  f"{message['content']['evalue']}")
                if message["msg_type"] == "execute_reply":
                    break
    finally:
        socket_.close()
    return errors


def _code_cells(student: Student) -> list[str]:
    """The code cells of the student's own copy of Chapter 1, read through the contents API."""
    status, model = student.api(f"user/{student.name}/api/contents/{CHAPTER}")
    assert status == 200, f"{student.name} has no {CHAPTER} ({status})"
    return [cell["source"] for cell in model["content"]["cells"] if cell["cell_type"] == "code"]


class _Process:
    """One process as /proc tells it: its PID, its parent's, its owner, its resident memory (kB)
    and its command line."""

    def __init__(self, folder: Path):
        fields = dict(line.split(":", 1) for line in (folder / "status").read_text().splitlines()
                      if ":" in line)
        self.pid, self.parent = int(folder.name), int(fields["PPid"])
        self.uid = int(fields["Uid"].split()[0])
        self.rss_kb = int(fields["VmRSS"].split()[0]) if "VmRSS" in fields else 0
        self.command = (folder / "cmdline").read_bytes().replace(b"\0", b" ").decode()


def _processes() -> list[_Process]:
    """Every process that is still there when it is read."""
    found = []
    for folder in Path("/proc").glob("[0-9]*"):
        try:
            found.append(_Process(folder))
        except (OSError, KeyError):  # gone meanwhile
            continue
    return found


def _memory_mb(uid: int) -> dict[str, float]:
    """Resident memory (MB) of the account's processes, by kind: its server and its kernels."""
    found: dict[str, float] = {}
    for process in _processes():
        if process.uid == uid:
            kind = "kernel" if "ipykernel" in process.command else "server"
            found[kind] = found.get(kind, 0.0) + process.rss_kb / 1024
    return found


def _kill(pids) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _with_descendants(roots: list[int]) -> list[int]:
    """``roots`` and every process started under them."""
    table, found = _processes(), list(roots)
    for pid in found:
        found += [p.pid for p in table if p.parent == pid and p.pid not in found]
    return found


def _stop_accounts_processes(uid: int) -> None:
    _kill(process.pid for process in _processes() if process.uid == uid)


@pytest.fixture
def accounts():
    """The five students' Unix accounts, homes of mode 0700 in a new folder of /tmp (pytest's
    own folders are closed to other accounts); deleted at the end with every process they own."""
    homes = Path(tempfile.mkdtemp(prefix="sbr-hub-homes-"))
    homes.chmod(0o755)
    made = []
    try:
        for name in STUDENTS:
            subprocess.run(["useradd", "--create-home", "--home-dir", str(homes / name),
                            "--shell", "/bin/sh", name], check=True, capture_output=True)
            made.append(name)
            (homes / name).chmod(0o700)
        yield {name: pwd.getpwnam(name) for name in STUDENTS}
    finally:
        for name in made:
            _stop_accounts_processes(pwd.getpwnam(name).pw_uid)
            subprocess.run(["userdel", "--remove", name], capture_output=True)
        shutil.rmtree(homes, ignore_errors=True)


@pytest.fixture
def class_python():
    """A Python with the course's packages that every account can run. The course's virtual
    environment may rest on a Python in root's home, closed to other accounts (pyenv's, on these
    machines): then the class gets Debian's python3 of the same version in a virtual environment
    of its own that reads the course environment's packages (a .pth file)."""
    system = Path("/usr/bin/python3")
    readable = all(os.stat(parent).st_mode & 0o001 for parent in Path(sys.executable).resolve()
                   .parents)
    if readable or not system.exists():
        yield sys.executable
        return
    version = subprocess.run([str(system), "-c", "import sys; print(sys.version_info[:2])"],
                             capture_output=True, text=True).stdout.strip()
    assert version == str(sys.version_info[:2]), f"Debian's python3 is {version}"
    folder = Path(tempfile.mkdtemp(prefix="sbr-hub-python-"))
    folder.chmod(0o755)
    subprocess.run([str(system), "-m", "venv", "--without-pip", str(folder)], check=True)
    site_packages = next(folder.glob("lib/python3*/site-packages"))
    course = next(Path(sys.prefix).glob("lib/python3*/site-packages"))
    (site_packages / "course.pth").write_text(f"import site; site.addsitedir({str(course)!r})\n")
    yield str(folder / "bin" / "python")
    shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture
def hub(tmp_path, accounts, class_python):
    """JupyterHub with the course's configuration on a free port of 127.0.0.1; stopped, with its
    proxy, by their PIDs at the end."""
    if not EDITION.is_dir():
        pytest.fail(f"{EDITION} is missing: run `make student` first")
    proxy = shutil.which("configurable-http-proxy")
    assert proxy, "configurable-http-proxy is not on PATH (make hub-test installs it)"
    state = tmp_path / "hub"
    port, proxy_api = _free_port(), _free_port()
    environment = os.environ | {
        "COURSE_PYTHON": class_python, "COURSE_EDITION": str(EDITION),
        "COURSE_STATE": str(state), "COURSE_HUB_URL": f"http://127.0.0.1:{port}",
        "COURSE_AUTHENTICATOR": "dummy"}
    log = (tmp_path / "hub.log").open("w")
    process = subprocess.Popen(
        [sys.executable, "-m", "jupyterhub", "-f", str(ROOT / "hub" / "jupyterhub_config.py"),
         f"--ConfigurableHTTPProxy.api_url=http://127.0.0.1:{proxy_api}",
         f"--JupyterHub.hub_port={_free_port()}"],
        cwd=tmp_path, env=environment, stdout=log, stderr=subprocess.STDOUT,
        start_new_session=True)
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(url + "hub/api", timeout=2)
                break
            except OSError:
                assert process.poll() is None, (tmp_path / "hub.log").read_text()[-3000:]
                assert time.monotonic() < deadline, "the hub did not answer within 60 s"
                time.sleep(0.5)
        yield url
    finally:
        proxy_pid = state / "proxy.pid"
        roots = [process.pid] + ([int(proxy_pid.read_text())] if proxy_pid.exists() else [])
        started = _with_descendants(roots)  # the proxy, and the servers before they drop root
        for account in accounts.values():  # the students' servers and kernels
            _stop_accounts_processes(account.pw_uid)
        process.terminate()  # the hub stops its proxy and servers itself
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
        _kill(started)
        log.close()


def test_a_class_of_five_logs_in_runs_chapter_1_at_once_and_keeps_to_its_own_files(
        hub, accounts):
    students = [Student(name, hub) for name in STUDENTS]
    for student in students:
        student.log_in()
    began = time.monotonic()
    for student in students:  # the hub starts them side by side; ready when all answer
        student.start_server()
    for student in students:
        student.wait_ready()
    started = time.monotonic() - began

    # each has their own copy of the student edition, in their own home
    for student in students:
        home = Path(accounts[student.name].pw_dir)
        copy = home / "learning-to-balance" / CHAPTER
        assert copy.read_bytes() == (EDITION / CHAPTER).read_bytes()
        assert copy.stat().st_uid == accounts[student.name].pw_uid

    cells = _code_cells(students[0])
    began = time.monotonic()
    assert asyncio.run(_run_notebook(students[0], cells)) == []
    alone = time.monotonic() - began
    began = time.monotonic()

    async def everyone():
        return await asyncio.gather(*(_run_notebook(s, _code_cells(s)) for s in students))

    assert asyncio.run(everyone()) == [[]] * len(students)
    together = time.monotonic() - began

    # through the hub: one student's token reaches no other student's server
    alice, bob = students[0], students[1]
    for method, path, body in (
            ("GET", f"user/{bob.name}/api/contents/{CHAPTER}", None),
            ("PUT", f"user/{bob.name}/api/contents/note.txt",
             {"type": "file", "format": "text", "content": "from alice"}),
            ("GET", f"hub/api/users/{bob.name}", None)):
        status, _ = alice.api(path, method, body)
        assert status in (403, 404), f"alice's {method} {path} answered {status}"
    # from a kernel: alice's code runs as alice, and bob's home is closed to her
    bob_home = accounts[bob.name].pw_dir
    probe = (f"import pathlib\nfor attempt in (lambda: list(pathlib.Path({bob_home!r})"
             f".iterdir()), lambda: pathlib.Path({bob_home!r}, 'x.txt').write_text('x')):\n"
             "    try:\n        attempt()\n        raise SystemExit('reached bob')\n"
             "    except PermissionError:\n        pass\n")
    assert asyncio.run(_run_notebook(alice, [probe])) == []
    assert not Path(bob_home, "x.txt").exists() and not Path(bob_home, "note.txt").exists()

    # the grading command finds every student's chapters where they are, a folder per student
    homes = Path(accounts[alice.name].pw_dir).parent
    chapters = course_chapters()
    found = find_submissions(homes, chapters)
    assert sorted(found.by_chapter) == sorted((name, stem) for name in STUDENTS
                                              for stem in chapters)
    assert all(len(files) == 1 for files in found.by_chapter.values()) and not found.unnamed

    memory = {name: _memory_mb(account.pw_uid) for name, account in accounts.items()}
    server = sum(m.get("server", 0.0) for m in memory.values()) / len(memory)
    kernel = max(m.get("kernel", 0.0) for m in memory.values())
    print(f"\nfive servers started in {started:.1f} s (first login: the edition copied)")
    print(f"Chapter 1 through the kernel API: {alone:.1f} s alone, {together:.1f} s for five at "
          f"once ({together / alone:.1f} times) on {os.cpu_count()} cores")
    print(f"memory per student: server {server:.0f} MB, and each running kernel up to "
          f"{kernel:.0f} MB after Chapter 1")
    slowdown = together / alone / (len(students) / os.cpu_count())  # 1: cores shared evenly
    print(f"a class of thirty, on paper: {30 * server / 1000:.1f} GB for thirty idle servers, "
          f"{30 * (server + kernel) / 1000:.1f} GB with a kernel each after Chapter 1; all "
          f"thirty running Chapter 1 at once on 8 cores take about "
          f"{alone * 30 / 8 * slowdown:.0f} s each ({slowdown:.2f} times the even share of "
          f"the cores measured here)")
