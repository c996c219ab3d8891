"""Fixtures of the package's suite: the `ftc` command the package is checked against.

The suite runs in a fresh venv with the wheel installed (python/install-wheel), never
against the source tree: `ftc` must import from site-packages."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def ftc_cli():
    """The `ftc` command: $FTC_BIN, else target/release/ftc (built when missing)."""
    cli = pathlib.Path(os.environ.get("FTC_BIN", ROOT / "target" / "release" / "ftc"))
    if not cli.is_file():
        subprocess.run(["cargo", "build", "--release", "--bin", "ftc"], cwd=ROOT, check=True)
    return cli


@pytest.fixture
def cli_json(ftc_cli, tmp_path):
    """`ftc SUBCOMMAND --FLAG document.json ARGS...` with `document` written to a file; the
    parsed JSON it prints."""

    def run(subcommand, flag, document, *args):
        path = tmp_path / "document.json"
        path.write_text(json.dumps(document))
        out = subprocess.run([str(ftc_cli), subcommand, flag, str(path), *args], check=True, capture_output=True, text=True)
        return out.stdout

    return run
