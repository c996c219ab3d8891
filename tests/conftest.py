"""Fixtures shared by the Python suites that talk to the service: build the real `ftc-api`
binary and start it on a free loopback port with a fresh data directory."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FTC_API = ROOT / "target" / "release" / "ftc-api"


@pytest.fixture(scope="session")
def start_ftc_api(tmp_path_factory):
    """A function that builds `ftc-api` (a no-op when it is up to date; skipped under
    `tests/run-all`, which built it, FTC_PREBUILT), starts it as
    `ftc-api --addr 127.0.0.1:0 --data-dir <fresh> ARGS...` and answers its base URL. Every
    server started stops with SIGTERM at the end of the session and must exit with status 0."""
    processes = []

    def start(*arguments: str) -> str:
        if not os.environ.get("FTC_PREBUILT"):
            subprocess.run(["cargo", "build", "--release", "-p", "ftc-api"], cwd=ROOT, check=True)
        data_dir = tmp_path_factory.mktemp("ftc-data")
        command = [str(FTC_API), "--addr", "127.0.0.1:0", "--data-dir", str(data_dir), *arguments]
        process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        processes.append(process)
        line = process.stdout.readline().strip()
        assert line.startswith("listening on http://127.0.0.1:"), f"unexpected first line: {line!r}"
        return line.removeprefix("listening on ")

    yield start
    for process in processes:
        process.terminate()
        try:
            assert process.wait(timeout=30) == 0, "ftc-api did not exit cleanly on SIGTERM"
        except subprocess.TimeoutExpired:
            process.kill()
            raise
