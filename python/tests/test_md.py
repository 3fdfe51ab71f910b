"""MD from Python: the same seed gives the same run as the command line (state digest and the per-interval
forces of intervals.csv), a checkpoint written from Python resumes from the command line and the other way round,
and KeyboardInterrupt stops a long call between intervals."""

import json
import threading
import time
import _thread

import numpy as np
import pytest

import grancasimir as gc
from conftest import assert_bitwise, read_csv

# A small system (191 disks) with short intervals: each run takes well under a second.
SMALL = """phi = 0.4
alpha = 0.8
box_side = 40.0

[[intruder]]
x = 12.0
y = 20.0
radius = 4.0

[[intruder]]
x = 28.0
y = 20.0
radius = 4.0

[md]
tau = 10.0
warmup = 20.0
samples = 1
seed = 7
"""


@pytest.fixture()
def small_config(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


def summary_digest(folder):
    return json.loads((folder / "summary.json").read_text())["state_digests"]


def interval_forces(folder, names):
    table = read_csv(folder / "intervals.csv")
    return np.stack([np.stack([table[f"F_x_{n}"], table[f"F_y_{n}"]], axis=-1) for n in names], axis=1)


def test_python_run_equals_the_cli_run_of_the_same_seed(cli, tmp_path, small_config):
    out = tmp_path / "cli-run"
    cli("md", small_config, "--intervals", "3", "--out", out)
    sim = gc.Simulation(gc.Configuration.from_toml(small_config), intervals=3)
    assert sim.seed == 7 and sim.settings["tau"] == 10.0 and sim.disk_count == 191
    sim.warm_up()
    records = sim.run_intervals(3)
    assert summary_digest(out) == [sim.state_digest]
    assert records["force"].shape == (3, 2, 2)
    assert_bitwise(records["force"], interval_forces(out, ["A", "B"]), "per-interval forces")
    table = read_csv(out / "intervals.csv")
    for key, column in [("temperature", "T_s_over_T_0"), ("pressure", "pressure"), ("duration", "duration")]:
        assert_bitwise(records[key], table[column], key)
    summary = json.loads((out / "summary.json").read_text())["results"]
    results = sim.results()
    assert results["forces"][0]["force_x"]["mean"] == summary["forces"][0]["force_x"]["mean"]
    assert results["intervals"] == 3 and results["seeds"] == [7]


def test_same_seed_same_run_however_the_intervals_are_split():
    config = gc.Configuration(60.0, [(22.0, 30.0, 4.0), (38.0, 30.0, 4.0)])
    keywords = dict(tau=10, warmup=20, samples=1, seed=3, schedule="global", intervals=2)
    sim = gc.Simulation(config, 0.3, **keywords)
    sim.run_intervals(2)  # warms up first
    again = gc.Simulation(config, 0.3, **keywords)
    again.warm_up()
    again.run_intervals(1)
    again.run_intervals(1)
    assert sim.state_digest == again.state_digest
    assert_bitwise(sim.records()["force"], again.records()["force"], "same seed, same forces")
    assert sim.settings["schedule"] == "global"


def test_python_checkpoint_resumes_from_the_cli(cli, tmp_path, small_config):
    straight = tmp_path / "straight"
    cli("md", small_config, "--intervals", "4", "--out", straight)
    sim = gc.Simulation(gc.Configuration.from_toml(small_config), intervals=4)
    sim.warm_up()
    sim.run_intervals(2)
    folder = tmp_path / "from-python"
    assert sim.save_checkpoint(folder) == folder
    assert (folder / "run.json").is_file() and (folder / "checkpoint.json").is_file()
    sim.run_intervals(1)
    sim.save_checkpoint(folder)  # the same run's folder: the checkpoint is replaced
    resumed = cli("md", "--resume", folder)
    assert "4 intervals" in resumed.stdout
    assert summary_digest(folder) == summary_digest(straight)
    assert_bitwise(interval_forces(folder, ["A", "B"]), interval_forces(straight, ["A", "B"]), "forces")
    # ... and a CLI run folder loads in Python and continues bitwise.
    short = tmp_path / "short"
    cli("md", small_config, "--intervals", "2", "--out", short)
    loaded = gc.Simulation.load_checkpoint(short)
    assert loaded.intervals_done == 2 and loaded.is_warmed_up
    loaded.run_intervals(2)
    assert summary_digest(straight) == [loaded.state_digest]


def test_checkpoint_folders_are_checked(tmp_path, small_config):
    sim = gc.Simulation(gc.Configuration.from_toml(small_config), intervals=2)
    sim.run_intervals(1)
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("chapter 1")
    with pytest.raises(ValueError, match="not written by grancasimir"):
        sim.save_checkpoint(foreign)
    assert (foreign / "thesis.tex").read_text() == "chapter 1"
    folder = tmp_path / "run"
    sim.save_checkpoint(folder)
    other = gc.Simulation(gc.Configuration.from_toml(small_config), seed=8)
    with pytest.raises(ValueError, match="edited after the run started"):
        other.save_checkpoint(folder)
    checkpoint = folder / "checkpoint.json"
    checkpoint.write_text(checkpoint.read_text().replace('"seed":7', '"seed":9', 1))
    with pytest.raises(ValueError, match="checkpoint"):
        gc.Simulation.load_checkpoint(folder)
    with pytest.raises(ValueError, match="is it an `md` run folder"):
        gc.Simulation.load_checkpoint(tmp_path / "nothing-here")


def test_keyboard_interrupt_stops_between_intervals():
    config = gc.Configuration(40.0, [(12.0, 20.0, 4.0), (28.0, 20.0, 4.0)])
    sim = gc.Simulation(config, 0.4, tau=10, warmup=20, samples=1)
    sim.warm_up()
    # The timer thread can only run while run_intervals has released the GIL.
    timer = threading.Timer(0.3, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run_intervals(10_000_000)
    timer.join()
    assert time.monotonic() - started < 30
    done = sim.intervals_done
    assert 0 < done < 10_000_000
    assert sim.records()["index"].tolist() == list(range(done))
