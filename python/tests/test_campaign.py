"""`ftc.campaign` against `ftc campaign`: the same cases and aggregates, the same CSV table;
the progress it reports; Ctrl-C stops it within a second and returns what was flown."""

import json
import os
import signal
import sys
import threading
import time

import pytest

import ftc

#: Six cases: a grid over the controller and seeded draws of the thrust's final LOE factor.
SPEC = {
    "scenario": {"duration": 20, "output_interval": 0.1},
    "variations": [
        {"path": "/controller", "values": ["ftc", "baseline"]},
        {"path": "/faults/T/points/2/1", "uniform": [0.4, 0.9]},
    ],
    "samples": 3,
    "seed": 7,
    "success": {"max_rms_error": {"chi": 0.002}},
}


def test_the_cases_and_aggregates_are_the_cli_campaign(cli_json):
    result = ftc.campaign(SPEC, threads=2, progress=False)
    cli = json.loads(cli_json("campaign", "--spec", SPEC, "--quiet"))
    assert result.to_dict() == cli
    assert result.total == len(result) == 6 and not result.cancelled
    assert result.cases == cli["cases"] and result.aggregates == cli["aggregates"]
    assert {case["parameters"]["/controller"] for case in result.cases} == {"ftc", "baseline"}
    assert cli["aggregates"]["successes"] == sum(case["success"] for case in result.cases) > 0


def test_the_table_is_the_cli_csv(cli_json):
    result = ftc.campaign(SPEC, threads=1, progress=False)
    assert result.to_csv() == cli_json("campaign", "--spec", SPEC, "--quiet", "--format", "csv")
    table = result.table()
    assert table["index"] == list(range(6)) and table["/controller"][:2] == ["ftc", "ftc"]
    frame = result.to_pandas()
    assert list(frame.columns) == list(table) and len(frame) == 6
    assert frame["rms_error_chi"].tolist() == [case["metrics"]["rms_error"]["chi"] for case in result.cases]


def test_progress_calls_back_as_cases_finish():
    seen = []
    ftc.campaign(SPEC, threads=2, progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (6, 6)
    assert all(total == 6 for _, total in seen)
    assert [done for done, _ in seen] == sorted(done for done, _ in seen), "monotonic"


def test_progress_bar_with_tqdm(capsys):
    ftc.campaign(SPEC, threads=2)
    err = capsys.readouterr().err
    assert "6/6" in err and "case/s" in err, err


def test_progress_line_without_tqdm(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    ftc.campaign(SPEC, threads=2)
    err = capsys.readouterr().err
    assert err.endswith("\r6/6 cases\n"), repr(err)


def test_ctrl_c_stops_the_campaign_and_returns_what_was_flown():
    # 2000 cases of 10 s of flight (about 10 ms each): more than ten seconds of work on two
    # threads, so that the interrupt after 0.3 s lands well inside it however loaded the
    # machine (with 2 s cases, a few ms each, one loaded run flew all 2000 before the
    # interrupt was answered).
    spec = {"scenario": {"duration": 10}, "variations": [{"path": "/gains/zeta", "uniform": [40, 60]}], "samples": 2000}
    sent = {}

    def interrupt():
        sent["at"] = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.3, interrupt)
    timer.start()
    result = ftc.campaign(spec, threads=2, progress=False)
    returned = time.monotonic()
    timer.join()
    assert result.cancelled and 0 < len(result) < 2000, len(result)
    assert returned - sent["at"] < 1.0, "stopped within a second"
    assert result.total == 2000
    indices = [case["index"] for case in result.cases]
    assert indices == sorted(indices) and all(case["status"] == "completed" for case in result.cases)
    # Case i is drawn from (seed, i) alone: the first cases of a smaller campaign are the same.
    again = ftc.campaign({**spec, "samples": indices[-1] + 1}, threads=2, progress=False)
    assert [again.cases[i] for i in indices] == result.cases, "the flown cases are those of the whole campaign"
