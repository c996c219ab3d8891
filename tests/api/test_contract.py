"""Every preset, of every built-in plant, and its run conform to the committed OpenAPI document.

Schemathesis (test_schemathesis.py) draws requests at random; this checks the documents a
user starts from, one by one: each preset as `GET /v1/presets/{name}` returns it, and the
result of a short run of it, validated with jsonschema against `openapi.yaml`.
"""

from pathlib import Path

import jsonschema
import pytest
import requests
import yaml
from referencing import Registry, Resource
from referencing.jsonschema import DRAFT202012

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def contract():
    """The committed document's component schemas, as a validator factory."""
    document = yaml.safe_load((ROOT / "openapi.yaml").read_text())
    registry = Registry().with_resource("urn:openapi", Resource.from_contents(document, default_specification=DRAFT202012))

    def validator(name):
        return jsonschema.Draft202012Validator({"$ref": f"urn:openapi#/components/schemas/{name}"}, registry=registry)

    return validator


def assert_conforms(validator, value, what):
    errors = sorted(validator.iter_errors(value), key=lambda e: list(e.absolute_path))
    assert not errors, f"{what}: " + "; ".join(f"{list(e.absolute_path)}: {e.message[:200]}" for e in errors[:5])


def test_every_preset_and_its_run_conform(server_url, contract):
    presets = requests.get(f"{server_url}/v1/presets", timeout=30).json()
    names = [preset["name"] for preset in presets]
    assert {"paper", "quadrotor", "quadrotor-robust"} <= set(names), names
    scenario, result = contract("Scenario"), contract("SimResult")
    plants = set()
    for name in names:
        document = requests.get(f"{server_url}/v1/presets/{name}", timeout=30).json()
        assert_conforms(scenario, document, f"preset {name}")
        run = requests.post(
            f"{server_url}/v1/simulations",
            json={"preset": name, "duration": 0.5, "output_interval": 0.1},
            timeout=60,
        )
        assert run.status_code == 200, f"{name}: {run.status_code} {run.text[:300]}"
        body = run.json()
        assert_conforms(result, body, f"the run of {name}")
        assert len(body["time"]) == 6, name
        # A UAV result names no plant (its wire form as it always was).
        plants.add(body.get("plant", "uav"))
    assert plants == {"uav", "quadrotor"}


def test_a_section_named_for_no_plant_does_not_conform(contract):
    """The check above can fail: a state named for neither plant is refused by the schema."""
    errors = list(contract("PerState_f64").iter_errors({"V": 1.0, "v_y": 2.0, "chi": 3.0}))
    assert errors, "a mix of the UAV's and the quadrotor's names conforms"
    assert contract("PerState_f64").is_valid({"v_x": 1.0, "v_y": 2.0, "v_z": 3.0})
