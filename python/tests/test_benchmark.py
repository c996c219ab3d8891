"""`ftc.benchmark` of the core's designs against `ftc benchmark`, and the console command
`ftc-score` the wheel installs."""

import json
import pathlib
import shutil
import subprocess
import sys

import ftc


def test_the_designs_report_is_the_cli_report(ftc_cli, tmp_path):
    report = ftc.benchmark(design="paper", reduced=True, cases=["paper", "noise"], output=tmp_path / "py", progress=False)
    subprocess.run([str(ftc_cli), "benchmark", "--design", "paper", "--reduced", "--case", "paper", "--case", "noise",
                    "--quiet", "-o", str(tmp_path / "cli")], check=True, capture_output=True)
    cli = json.loads((tmp_path / "cli" / "report.json").read_text())
    assert report["designs"] == cli["designs"]
    assert report["case_names"] == ["paper", "noise"] and report["reduced"]
    assert json.loads((tmp_path / "py" / "report.json").read_text()) == report
    for name in ("report.md", "report.html"):
        assert (tmp_path / "py" / name).read_text() == (tmp_path / "cli" / name).read_text().replace(cli["commit"], report["commit"])


def test_the_console_command_scores_a_design(tmp_path):
    command = shutil.which("ftc-score", path=str(pathlib.Path(sys.executable).parent))
    assert command, "the wheel installs ftc-score beside the interpreter"
    out = subprocess.run([command, "--design", "baseline", "--reduced", "--case", "paper", "--quiet", "-o", str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert list(report["designs"]) == ["baseline"]
    assert report["designs"]["baseline"]["cases"]["paper"]["success_rate"] == 0.0, "without FTC the faults cost the tracking"
    assert "baseline: 0.0 % of" in out.stderr


def test_the_console_command_refuses_bad_arguments(tmp_path):
    command = shutil.which("ftc-score", path=str(pathlib.Path(sys.executable).parent))
    out = subprocess.run([command, str(ftc.fmu("FtcController")), "--parameter", "nope=1", "--reduced", "-o", str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode != 0 and "no variable `nope`" in out.stderr
    out = subprocess.run([command, "--design", "paper", "--case", "nope", "-o", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode != 0 and "nope" in out.stderr
    assert not (tmp_path / "report.json").exists()
