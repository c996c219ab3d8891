"""Schemathesis against the live server: no 5xx, and every response conforms to the OpenAPI document.

Runs the schemathesis command line (its pytest plugin does not work with pytest 9) against
the server of the `server_url` fixture, with the document that server serves.
"""

import os
import subprocess
import sys
from pathlib import Path

CHECKS = [
    "not_a_server_error",
    "status_code_conformance",
    "content_type_conformance",
    "response_headers_conformance",
    "response_schema_conformance",
]


def test_responses_conform_and_no_server_error(server_url, tmp_path):
    schemathesis = Path(sys.executable).with_name("schemathesis")
    command = [
        str(schemathesis),
        "run",
        f"{server_url}/openapi.json",
        "--checks",
        ",".join(CHECKS),
        "--max-examples",
        "40",
        "--seed",
        "1",
        "--request-timeout",
        "60",
        "--continue-on-failure",
        "--report",
        "junit",
        "--report-dir",
        str(tmp_path),
    ]
    # In tmp_path, so that schemathesis leaves no cache in the checkout.
    run = subprocess.run(command, capture_output=True, text=True, timeout=1200, cwd=tmp_path, env={**os.environ, "NO_COLOR": "1"})
    assert run.returncode == 0, f"schemathesis failed:\n{run.stdout}\n{run.stderr}"
    assert "No issues found" in run.stdout or " passed" in run.stdout, run.stdout
