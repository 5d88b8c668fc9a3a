"""The install check, run as a student runs it: ``python -m sbrlib.course.test_install``."""

import subprocess
import sys


def test_install_check_reports_versions_and_a_balanced_episode():
    result = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m",
                             "sbrlib.course.test_install"], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "torch" in result.stdout and "MISSING" not in result.stdout
    assert result.stdout.rstrip().endswith("all good")
    assert result.stderr == ""
