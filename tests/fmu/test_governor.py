"""The controller FMU's reference governor (Boolean parameter `governor`, outputs r_gov_V
r_gov_gamma r_gov_chi; README "Graceful degradation"): fmpy flies the T2 document's severe
combined case (examples/campaigns/t2-severe-combined.json: thrust, load factor and bank each
down to 0.5, at 10, 20 and 30 s) with the governor on through the two FMUs (FMI 2.0 and 3.0
Co-Simulation) and equals `ftc simulate --mode sampled` of the same scenario to 1e-9, the
governed commands included."""

import copy
import json
import math

import numpy as np
import pytest

from ftc_cosim import ROOT
from test_fault_kinds import H, ZERO, assert_equals_core, core, fly_fmus

GOVERNED = ["r_gov_V", "r_gov_gamma", "r_gov_chi"]


def t2_scenario(governor):
    campaign = json.loads((ROOT / "examples" / "campaigns" / "t2-severe-combined.json").read_text())
    scenario = copy.deepcopy(campaign["scenario"])
    # The plant FMU's disturbance is built in only with the paper's faults (scenario = 1): none here.
    scenario["disturbance"] = {"V": ZERO, "gamma": ZERO, "chi": ZERO}
    scenario["gains"] = {"governor": governor}
    scenario.update(mode="sampled", duration=40.0, comm_step=H, output_interval=H)
    return scenario


@pytest.mark.parametrize("folder", ["", "fmi3/"], ids=["fmi2", "fmi3"])
def test_the_governed_t2_case_through_the_fmus_equals_the_core(fmu_dir, simulate, tmp_path, folder):
    scenario = t2_scenario(governor=True)
    result = core(simulate, tmp_path, scenario)
    time, rows = fly_fmus(fmu_dir, folder, scenario, built_in=False, extra=GOVERNED)
    assert_equals_core(result, time, rows)
    for i, name in enumerate(GOVERNED):
        np.testing.assert_allclose(rows[:, 9 + i], result["signals"][name], rtol=1e-9, atol=1e-9, err_msg=name)
    # The governor acts: after the faults it asks for less heading than the mission.
    gap = np.abs(np.array(result["signals"]["r_gov_chi"]) - result["signals"]["r_chi"])
    assert math.degrees(gap.max()) > 1.0, math.degrees(gap.max())
    assert gap[: int(10.0 / H)].max() == 0.0, "the mission is feasible before the first fault"


def test_governor_off_passes_the_mission_through(fmu_dir, simulate, tmp_path):
    scenario = t2_scenario(governor=False)
    time, rows = fly_fmus(fmu_dir, "", scenario, built_in=False, extra=GOVERNED)
    result = core(simulate, tmp_path, scenario)
    assert_equals_core(result, time, rows)
    for i, name in enumerate(["r_V", "r_gamma", "r_chi"]):
        np.testing.assert_array_equal(rows[:, 9 + i], result["signals"][name], err_msg=name)
