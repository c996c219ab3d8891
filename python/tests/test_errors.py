"""Rejected scenarios and campaigns raise `ftc.ScenarioError` with the JSON Pointer of the
field and the CLI's message; nothing the core rejects surfaces as a panic."""

import json
import subprocess

import pytest

import ftc

#: (document, the pointer of the field the core rejects).
BAD = [
    ({"step": -0.001}, "/step"),
    ({"gains": {"sigma_min": [0.0, 0.2, 0.2]}}, "/gains/sigma_min/0"),
    ({"gains": {"P": [0.3, "a", 1]}}, "/gains/P/1"),
    ({"warp": 9}, "/warp"),
    ({"plant": {"mass": 9}}, "/plant/mass"),
    ({"preset": "moon"}, "/preset"),
    ({"controller": "pid"}, "/controller"),
    ({"faults": {"T": {"points": [[0, 1], [2, 1], [1, 0]]}}}, "/faults/T/points/2"),
    # A plant document that no actuator steers.
    ({"plant": {"name": "tanks", "states": [{"name": "h", "initial": 1}], "actuators": [{"name": "q", "trim": 0}], "f": {"h": "-h"}}}, "/plant/actuators/0"),
]


@pytest.mark.parametrize("document, pointer", BAD, ids=[p for _, p in BAD])
def test_a_bad_field_is_named_as_the_cli_names_it(ftc_cli, tmp_path, document, pointer):
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.simulate(document)
    error = caught.value
    assert isinstance(error, ValueError)
    assert error.pointer == pointer and error.message and str(error) == f"{pointer}: {error.message}"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    cli = subprocess.run([str(ftc_cli), "simulate", "--scenario", str(path)], capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"ftc: invalid scenario: {error}"


def test_scenario_validates_too():
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.scenario("paper", duration=1e6)
    assert caught.value.pointer == "/duration"
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.scenario("moon")
    assert caught.value.pointer == "/preset" and "known: paper" in caught.value.message


def test_malformed_text_and_non_finite_numbers():
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.simulate("{")
    assert caught.value.pointer == "" and "malformed JSON" in caught.value.message
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.simulate("[1]")
    assert caught.value.pointer == "" and "object" in caught.value.message
    with pytest.raises(ValueError, match="not JSON compliant"):
        ftc.simulate({"step": float("nan")})


@pytest.mark.parametrize(
    "spec, pointer",
    [
        ({"samples": "x"}, "/samples"),
        ({"variations": [{"path": "/gains/zeta", "values": [1], "extra": 1}]}, "/variations/0"),
        ({"variations": [{"path": "/gains/nope", "values": [1, 2]}]}, "/variations/0/path"),
    ],
)
def test_a_bad_campaign_names_the_field(spec, pointer):
    with pytest.raises(ftc.ScenarioError) as caught:
        ftc.campaign(spec, progress=False)
    assert caught.value.pointer.startswith(pointer), (caught.value.pointer, caught.value.message)


def test_an_invalid_case_is_a_case_not_an_exception():
    result = ftc.campaign({"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [50, -1]}]},
                          progress=False)
    statuses = [case["status"] for case in result.cases]
    assert statuses == ["completed", "invalid"]
    assert "/gains/zeta" in result.cases[1]["message"]


def test_unknown_fmu_and_fmi_version():
    with pytest.raises(ValueError, match="no packaged FMU 'Nope'.*FtcController"):
        ftc.fmu("Nope")
    with pytest.raises(ValueError, match="fmi must be one of"):
        ftc.fmu("FtcController", fmi="1.0")
