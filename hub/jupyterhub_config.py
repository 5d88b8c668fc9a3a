"""JupyterHub for a class: every student logs in, gets a JupyterLab server of their own, running
as their own Unix account, on their own copy of the student edition.

A recipe for one Linux machine (``book/instructors.md``, "A class on JupyterHub", says how to use
it); ``make hub-test`` serves five students with it on 127.0.0.1. Everything it needs is in the
environment variables below, which the instructor sets before ``jupyterhub -f`` this file:

- ``COURSE_PYTHON``: the Python of the course's virtual environment (``.venv/bin/python``), which
  every student's server and kernel run. Every account must be able to run it: make that
  environment from a Python outside any home (Debian's ``/usr/bin/python3``, say), not pyenv's.
- ``COURSE_EDITION``: the student edition (``make student`` writes it to ``_build/student``),
  readable by every account. A student's server starts with
  ``python -m sbrlib.course.instructor.workspace EDITION ~/learning-to-balance --then ...``: the first
  login copies every chapter into the student's home; later starts copy only a chapter that
  changed, beside the student's own as ``NAME (updated).ipynb``, never over it. To hand out an
  updated chapter, rebuild the edition; each student receives it at their server's next start.
- ``COURSE_HUB_URL`` (default ``http://127.0.0.1:8000``): where the hub listens. Put it behind
  TLS (a reverse proxy) before students reach it from other machines.
- ``COURSE_STATE``: a folder of the hub's own (its database, cookie secret and proxy token).
- ``COURSE_AUTHENTICATOR`` (default ``pam``: the machine's own accounts and passwords). ``dummy``
  takes any password and is for tests only.

Each student is a Unix account with a home of mode 0700, so no student reads another's files,
through the hub (each server answers its own user only) or from a kernel (the kernel runs as its
student). Submissions are the chapters in each home's ``learning-to-balance/``: the grading
command reads them there, a folder per student (``make grade SUBMISSIONS=/home``).
"""

import os
from pathlib import Path

c = get_config()  # noqa: F821 - JupyterHub defines it when it loads this file

python = os.environ["COURSE_PYTHON"]
edition = str(Path(os.environ["COURSE_EDITION"]).resolve())
state = Path(os.environ["COURSE_STATE"])
state.mkdir(parents=True, exist_ok=True)

c.JupyterHub.bind_url = os.environ.get("COURSE_HUB_URL", "http://127.0.0.1:8000")
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.db_url = f"sqlite:///{state / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(state / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(state / "jupyterhub.pid")
c.ConfigurableHTTPProxy.pid_file = str(state / "proxy.pid")
c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:8001"
c.JupyterHub.authenticator_class = os.environ.get("COURSE_AUTHENTICATOR", "pam")
c.Authenticator.allow_all = True  # every account of the machine that logs in is a student

# A server of their own, as their own account, in their home, on their copy of the edition
c.JupyterHub.spawner_class = "localprocess"
c.Spawner.cmd = [python, "-m", "sbrlib.course.instructor.workspace", edition, "learning-to-balance",
                 "--then", python, "-m", "jupyterhub.singleuser"]
c.Spawner.notebook_dir = "~/learning-to-balance"
c.Spawner.default_url = "/lab"
c.Spawner.http_timeout = 120  # the first start copies the edition and starts JupyterLab
