"""Fixtures for the HTTP service: the real `ftc-api` binary on a free loopback port."""

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "ftc-api"

#: Compute budget of the server under test (state-steps): one comparison of the paper at 1 ms,
#: so that generated scenarios stay quick while every code path is reachable.
MAX_WORK = 2 * 60_000 * 17

#: Campaign limits of the server under test: generated campaigns stay small, and the store
#: fills after a few, so repeated POSTs meet the documented 422 instead of exhausting the machine.
MAX_CAMPAIGN_CASES = 8
MAX_CAMPAIGNS = 16


def build_server() -> Path:
    """Builds the release binary (a no-op when it is up to date)."""
    subprocess.run(["cargo", "build", "--release", "-p", "ftc-api"], cwd=ROOT, check=True)
    return BINARY


@pytest.fixture(scope="session")
def server_url(tmp_path_factory):
    """Starts `ftc-api --addr 127.0.0.1:0` with a fresh data directory, yields its base URL, stops it with SIGTERM."""
    binary = build_server()
    data_dir = tmp_path_factory.mktemp("ftc-data")
    process = subprocess.Popen(
        [
            str(binary),
            "--addr",
            "127.0.0.1:0",
            "--max-work",
            str(MAX_WORK),
            "--timeout",
            "30",
            "--data-dir",
            str(data_dir),
            "--max-campaign-cases",
            str(MAX_CAMPAIGN_CASES),
            "--max-campaigns",
            str(MAX_CAMPAIGNS),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        line = process.stdout.readline().strip()
        assert line.startswith("listening on http://127.0.0.1:"), f"unexpected first line: {line!r}"
        yield line.removeprefix("listening on ")
    finally:
        process.terminate()
        try:
            assert process.wait(timeout=30) == 0, "ftc-api did not exit cleanly on SIGTERM"
        except subprocess.TimeoutExpired:
            process.kill()
            raise
