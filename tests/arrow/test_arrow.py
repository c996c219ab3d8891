"""pyarrow reads the Arrow IPC results of the service and of `ftc simulate --format arrow`:
every column equals the JSON result bit for bit; the schema carries the units, the last
batch the status, metrics and solver statistics."""

import json
import os
import struct
import subprocess
import time
import urllib.request
from pathlib import Path

import pyarrow as pa
import pytest

ROOT = Path(__file__).resolve().parents[2]
ARROW = "application/vnd.apache.arrow.stream"
SCENARIO = {"solver": "dopri5", "duration": 30, "output_interval": 0.001}


@pytest.fixture(scope="module")
def server_url(start_ftc_api):
    return start_ftc_api()


def post(url, scenario, accept):
    request = urllib.request.Request(
        url + "/v1/simulations",
        data=json.dumps(scenario).encode(),
        headers={"Content-Type": "application/json", "Accept": accept},
    )
    with urllib.request.urlopen(request, timeout=60) as response:
        return response.headers["Content-Type"], response.read()


def read_stream(data):
    """The table, the schema and the custom metadata of the last batch."""
    reader = pa.ipc.open_stream(data)
    batches, last = [], None
    while True:
        try:
            batch, metadata = reader.read_next_batch_with_custom_metadata()
        except StopIteration:
            break
        batches.append(batch)
        last = metadata
    return pa.Table.from_batches(batches, schema=reader.schema), reader.schema, last


def bits(values):
    return [struct.pack("<d", v) for v in values]


def assert_equals_json(table, schema, summary, result):
    assert table.column_names == ["time", *result["signals"].keys()]
    assert table.num_rows == len(result["time"])
    for field in schema:
        assert field.type == pa.float64() and not field.nullable
    assert bits(table.column("time").to_pylist()) == bits(result["time"])
    for name, values in result["signals"].items():
        assert bits(table.column(name).to_pylist()) == bits(values), name
    # Units in the schema: on every field and as the JSON map.
    assert json.loads(schema.metadata[b"units"]) == result["units"]
    for name, unit in result["units"].items():
        assert schema.field(name).metadata[b"unit"].decode() == unit
    # The run's summary with the last batch.
    assert summary[b"status"].decode() == result["status"]
    assert json.loads(summary[b"metrics"]) == result["metrics"]
    assert json.loads(summary[b"solver_stats"]) == result["solver_stats"]


def test_http_stream_equals_the_json_result(server_url):
    content_type, data = post(server_url, SCENARIO, ARROW)
    assert content_type == ARROW
    _, text = post(server_url, SCENARIO, "application/json")
    result = json.loads(text)
    table, schema, summary = read_stream(data)
    assert table.num_rows == 30_001
    assert_equals_json(table, schema, summary, result)
    # Bytes: 8 per value plus under 5 % of framing.
    values = 8 * table.num_rows * table.num_columns
    assert values <= len(data) < 1.05 * values
    # dopri5 took far fewer steps than samples.
    assert 100 < json.loads(summary[b"solver_stats"])["accepted"] < 3_000


def test_cli_file_equals_the_json_result(tmp_path):
    # tests/run-all's `cargo test --release --workspace` built it (FTC_PREBUILT); a build of
    # the bins alone would resolve other features and compile part of the tree again.
    if not os.environ.get("FTC_PREBUILT"):
        subprocess.run(["cargo", "build", "--release", "--workspace", "--bins"], cwd=ROOT, check=True)
    ftc = ROOT / "target" / "release" / "ftc"
    arrows = tmp_path / "paper.arrows"
    args = ["simulate", "--solver", "dopri5", "--duration", "30", "--output-interval", "0.001"]
    subprocess.run([ftc, *args, "--format", "arrow", "--output", arrows], check=True, capture_output=True)
    result = json.loads(subprocess.run([ftc, *args], check=True, capture_output=True).stdout)
    with pa.OSFile(str(arrows)) as f:
        table, schema, summary = read_stream(f)
    assert_equals_json(table, schema, summary, result)


def test_campaign_cases_as_arrow(server_url):
    spec = {"scenario": {"duration": 2}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}]}
    request = urllib.request.Request(server_url + "/v1/campaigns", data=json.dumps(spec).encode(), headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=30) as response:
        campaign_id = json.load(response)["id"]
    deadline = time.monotonic() + 60
    while True:
        with urllib.request.urlopen(f"{server_url}/v1/campaigns/{campaign_id}", timeout=30) as response:
            detail = json.load(response)
        if detail["status"] == "completed":
            break
        assert time.monotonic() < deadline, detail
        time.sleep(0.05)
    request = urllib.request.Request(f"{server_url}/v1/campaigns/{campaign_id}", headers={"Accept": ARROW})
    with urllib.request.urlopen(request, timeout=30) as response:
        assert response.headers["Content-Type"] == ARROW
        table = pa.ipc.open_stream(response.read()).read_all()
    assert table.column("index").to_pylist() == [0, 1]
    assert table.column("/gains/zeta").to_pylist() == [30.0, 50.0]
    cases = {c["index"]: c for c in detail["cases"]}
    for i in range(2):
        assert table.column("rms_error_chi")[i].as_py() == cases[i]["metrics"]["rms_error"]["chi"]
