"""`ftc.simulate` against `ftc simulate`: the same document gives the same result bit for
bit, and the signals reach numpy and Arrow without a copy."""

import json
import pathlib
import threading

import numpy as np
import pyarrow as pa
import pytest

import ftc

#: The quadrotor written as equations (plants/quadrotor.json): a plant document.
QUADROTOR = json.loads((pathlib.Path(__file__).resolve().parents[2] / "plants" / "quadrotor.json").read_text())

#: The paper's scenario, the baseline, the sampled loop, an adaptive solver, the paper's
#: design at a 10 ms communication step, where it diverges, the quadrotor's preset, and
#: the same flown by its plant document (the signals and metrics named by its channels).
DOCUMENTS = [
    {},
    {"controller": "baseline", "duration": 20},
    {"mode": "sampled", "comm_step": 0.002, "duration": 15, "output_interval": 0.01},
    {"solver": "dopri5", "duration": 10},
    {"mode": "sampled", "comm_step": 0.01},
    {"preset": "quadrotor", "duration": 20},
    {"preset": "quadrotor", "plant": QUADROTOR, "duration": 20},
]


@pytest.mark.parametrize("document", DOCUMENTS, ids=["paper", "baseline", "sampled", "dopri5", "diverges", "quadrotor", "plant-document"])
def test_the_result_is_the_cli_result_bit_for_bit(cli_json, document):
    cli = json.loads(cli_json("simulate", "--scenario", document))
    result = ftc.simulate(document)
    assert result.status == cli["status"]
    assert result.diverged_at == cli["diverged_at"] and result.message == cli["message"]
    # json.loads reads the CLI's shortest round-trip floats back to the very doubles.
    assert result.time.tobytes() == np.array(cli["time"], dtype=np.float64).tobytes()
    assert list(result.signals) == list(cli["signals"])
    for name, values in cli["signals"].items():
        assert result.signals[name].tobytes() == np.array(values, dtype=np.float64).tobytes(), name
    assert result.metrics == cli["metrics"]
    assert result.solver_stats == cli["solver_stats"]
    assert result.units == cli["units"]


def test_the_paper_completes_and_the_diverging_loop_says_where():
    paper = ftc.simulate()
    assert paper.status == "completed" and paper.diverged_at is None
    assert len(paper.time) == 60_001 and len(paper.signals) == 31
    assert paper.metrics["rms_error"]["chi"] < 1e-3, "the paper's heading tracking (Fig. 1)"
    diverged = ftc.simulate({"mode": "sampled", "comm_step": 0.01})
    assert diverged.status == "diverged" and 0 < diverged.diverged_at < 60
    assert diverged.time[-1] <= diverged.diverged_at
    assert "diverged" in repr(diverged)


def test_a_scenario_from_the_preset_and_overrides_is_what_the_cli_merges(cli_json):
    document = ftc.scenario("paper", controller="baseline", duration=5, gains={"m_max": 0.3})
    assert document["controller"] == "baseline" and document["gains"]["m_max"] == 0.3
    assert document["gains"]["zeta"] == ftc.scenario()["gains"]["zeta"], "sections merge key by key"
    cli = json.loads(cli_json("simulate", "--scenario", {"controller": "baseline", "duration": 5, "gains": {"m_max": 0.3}}))
    assert ftc.simulate(document).metrics == cli["metrics"]
    assert ftc.simulate(json.dumps(document)).metrics == cli["metrics"], "JSON text too"


def test_presets_and_plants(ftc_cli):
    import subprocess

    listed = subprocess.run([str(ftc_cli), "presets"], check=True, capture_output=True, text=True).stdout
    presets = ftc.presets()
    assert [line.split()[0] for line in listed.splitlines()] == list(presets)
    assert "paper" in presets and all(presets.values())
    plants = subprocess.run([str(ftc_cli), "plants"], check=True, capture_output=True, text=True).stdout
    assert [line.split()[0] for line in plants.splitlines()] == list(ftc.plants())
    assert {"uav", "quadrotor"} <= set(ftc.plants()) and all(ftc.plants().values())
    for name in presets:
        full = json.loads(subprocess.run([str(ftc_cli), "presets", name], check=True, capture_output=True, text=True).stdout)
        assert ftc.scenario(name) == full, name


def test_signals_are_the_computed_columns_without_a_copy():
    result = ftc.simulate({"duration": 2})
    v = result.signals["V"]
    # numpy does not own the memory: the core's vector does, kept by its container.
    assert not v.flags.owndata and type(v.base).__name__ == "PySliceContainer"
    assert v.dtype == np.float64 and v.flags.c_contiguous and not v.flags.writeable
    assert result.signals["V"] is v, "the same array on every access"
    with pytest.raises(ValueError):
        v[0] = 0.0


def test_to_arrow_shares_the_arrays_memory():
    result = ftc.simulate({"duration": 2})
    table = result.to_arrow()
    assert isinstance(table, pa.Table)
    assert table.column_names == ["time", *result.signals]
    assert table.num_rows == len(result.time) == 2001
    for name, array in [("time", result.time), *result.signals.items()]:
        chunk = table.column(name).chunk(0)
        assert chunk.buffers()[1].address == array.ctypes.data, f"{name} was copied"
        assert chunk.to_numpy(zero_copy_only=True).tobytes() == array.tobytes()
    schema = table.schema
    assert schema.field("gamma").metadata[b"unit"] == b"rad"
    assert schema.metadata[b"status"] == b"completed"
    assert json.loads(schema.metadata[b"metrics"]) == result.metrics
    # The table keeps the memory alive after the result has gone.
    expected = result.signals["chi"].copy()
    del result
    assert table.column("chi").to_numpy().tobytes() == expected.tobytes()


@pytest.mark.parametrize("preset", ["paper", "quadrotor"])
def test_to_arrow_equals_the_cli_arrow_stream(ftc_cli, tmp_path, preset):
    import subprocess

    path = tmp_path / f"{preset}.arrows"
    subprocess.run([str(ftc_cli), "simulate", "--preset", preset, "--duration", "3", "--format", "arrow", "-o", str(path)], check=True, capture_output=True)
    with pa.OSFile(str(path), "rb") as f:
        cli = pa.ipc.open_stream(f).read_all()
    table = ftc.simulate({"preset": preset, "duration": 3}).to_arrow()
    assert table.schema.remove_metadata() == cli.schema.remove_metadata()
    assert [f.metadata for f in table.schema] == [f.metadata for f in cli.schema]
    assert table.equals(cli), "the same columns, bit for bit"


def test_to_pandas():
    result = ftc.simulate({"duration": 1})
    frame = result.to_pandas()
    assert list(frame.columns) == ["time", *result.signals]
    assert len(frame) == 1001
    assert (frame["mu"].to_numpy() == result.signals["mu"]).all()
    assert frame.attrs["units"]["V"] == "m/s" and frame.attrs["metrics"] == result.metrics


def test_the_interpreter_runs_while_a_simulation_does():
    """The run releases the GIL: the main thread keeps running Python meanwhile (with the
    GIL held it would not run a single bytecode until the run ended)."""
    worker = threading.Thread(target=ftc.simulate, args=({"duration": 300, "output_interval": 1},))
    iterations = 0
    worker.start()
    while worker.is_alive():
        iterations += 1
    assert iterations > 10_000, iterations


def test_two_threads_simulate_at_once_and_agree():
    results = [None, None]

    def run(i):
        results[i] = ftc.simulate({"duration": 10})

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0].metrics == results[1].metrics
    assert results[0].signals["V"].tobytes() == results[1].signals["V"].tobytes()


def test_the_package_is_the_installed_wheel():
    import pathlib

    here = pathlib.Path(ftc.__file__).resolve()
    assert "site-packages" in here.parts, f"ftc imported from {here}, not from an installed wheel"
    assert (here.parent / "py.typed").is_file() and (here.parent / "_ftc.pyi").is_file()
