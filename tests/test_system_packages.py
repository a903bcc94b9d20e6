"""`make test` sets up its own system packages: on a machine without valgrind and chromium it
installs them (as root) or stops in its first seconds naming the one command to run."""

import os
import subprocess
import time
from pathlib import Path

SCRIPT = Path(__file__).parent / "system-packages.sh"


def bare_path(tmp_path: Path) -> str:
    """A PATH with only the tools the script itself needs: no valgrind, no chromium."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("bash", "id", "env"):
        for folder in ("/usr/bin", "/bin"):
            if Path(folder, tool).exists():
                (bin_dir / tool).symlink_to(Path(folder, tool))
                break
    return str(bin_dir)


def test_without_the_packages_and_without_root_it_stops_at_once_naming_the_command(tmp_path):
    env = {"PATH": bare_path(tmp_path), "FLEXLINK_ASSUME_NOT_ROOT": "1"}
    started = time.monotonic()
    result = subprocess.run(["/bin/bash", str(SCRIPT)], env=env, capture_output=True, text=True)
    assert time.monotonic() - started < 5
    assert result.returncode == 1
    assert "sudo apt-get install -y valgrind chromium" in result.stderr, result.stderr


def test_with_the_packages_present_it_does_nothing():
    result = subprocess.run(["bash", str(SCRIPT)], env=dict(os.environ), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
