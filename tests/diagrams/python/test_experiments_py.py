"""The scenarios and studies from Python (experiments_py.cpp, dac/studies.py): run_experiment
with a dict config gives the same log, bit for bit, as the example program with the same
--config file; the keys and errors are the --config file's; a small campaign's table."""

import gc
import json
import os
import subprocess

import numpy as np
import pytest

import dac

CONFIG = {"run": {"duration": 0.5}, "sensor": {"latency": 0.01}}


@pytest.mark.skipif(not os.environ.get("DAC_PLANAR_UNKNOWN"), reason="built without the examples")
def test_same_log_as_the_example_program(tmp_path):
    result = dac.run_experiment("planar_unknown", CONFIG)
    assert result["columns"][:3] == ["t", "level_set", "clearance"]
    log = result["log"]
    assert log.shape == (201, len(result["columns"])) and log.dtype == np.float64
    assert not log.flags["OWNDATA"] and log.base is not None  # the run's buffer, not a copy
    config_file = tmp_path / "c.json"
    config_file.write_text(json.dumps(CONFIG))
    subprocess.run([os.environ["DAC_PLANAR_UNKNOWN"], "--config", str(config_file), "--out",
                    str(tmp_path / "out"), "--no-plots"], check=True, capture_output=True)
    cpp = np.loadtxt(tmp_path / "out" / "planar_unknown.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(log, cpp)
    summary = json.loads((tmp_path / "out" / "planar_unknown.summary.json").read_text())
    for key in ("min_clearance_m", "penetration", "engage_times_s", "level_set_rms_engaged"):
        assert result["summary"][key] == summary[key], key
    del result
    gc.collect()
    np.testing.assert_array_equal(log, cpp)  # the array alone keeps the run's buffer alive


def test_default_config_has_every_key_and_reads_back():
    config = dac.default_config("lwr_phantom")
    assert config["run"]["duration"] == 30.0 and "sensor" in config and "plant" in config
    planar = dac.default_config("planar_known")
    planar["run"]["duration"] = 0.2
    assert dac.run_experiment("planar_known", planar)["log"].shape[0] > 10


def test_config_errors_are_the_config_files():
    with pytest.raises(ValueError, match=r"'run.durationx': unknown key \(known keys here: duration"):
        dac.run_experiment("planar_unknown", {"run": {"durationx": 0.5}})
    with pytest.raises(ValueError, match=r"'run.duration'"):
        dac.run_experiment("planar_unknown", {"run": {"duration": "long"}})
    with pytest.raises(ValueError, match=r"'run.duration'"):
        dac.run_experiment("planar_unknown", {"run": {"duration": -1.0}})
    with pytest.raises(ValueError, match=r"unknown scenario 'nope' \(lwr_phantom, planar_known"):
        dac.run_experiment("nope")
    with pytest.raises(TypeError, match="expected a dict, got list"):
        dac.run_experiment("planar_unknown", [1, 2])


def test_small_campaign_table(tmp_path):
    spec = {
        "name": "tiny",
        "scenario": "planar_unknown",
        "base": {"run": {"duration": 0.3}},
        "parameters": {"sensor.latency": {"range": [0.0, 0.05]}},
        "design": {"type": "latin_hypercube", "points": 3},
        "seeds": 1,
        "seed": 7,
        "metrics": ["min_clearance_m", "penetration"],
        "failure": {"metric": "min_clearance_m", "below": 0.0},
    }
    report = dac.run_campaign(spec, tmp_path / "campaign", workers=2)
    assert report["complete"] and report["total"] == 3 and report["ok"] == 3
    table = report["table"]
    np.testing.assert_array_equal(table["run"], [0, 1, 2])
    latency = table["sensor.latency"]
    assert np.all((latency >= 0.0) & (latency <= 0.05))
    assert np.all(np.isfinite(table["min_clearance_m"]))
    bad = dict(spec, parameters={"sensor.latencyx": {"range": [0.0, 0.05]}})
    with pytest.raises(ValueError, match="latencyx"):
        dac.run_campaign(bad, tmp_path / "bad")


def test_write_experiment_files_and_live_view(tmp_path, capfd):
    result = dac.write_experiment("planar_unknown", CONFIG, str(tmp_path), viewer_port=0)
    names = {os.path.basename(f) for f in result["files"]}
    assert {"planar_unknown.csv", "planar_unknown.summary.json", "planar_unknown.html"} <= names
    assert result["summary"]["min_clearance_m"] == dac.run_experiment(
        "planar_unknown", CONFIG)["summary"]["min_clearance_m"]
    printed = capfd.readouterr()
    assert "http://127.0.0.1:" in printed.out + printed.err  # the live viewer's address


def test_the_run_section_gives_the_simulators_settings_and_the_recorder_its_errors():
    assert dac.run_simulator_config({"integrator": "rk3"}).explicit_rk_order == 3
    assert dac.run_simulator_config({}).relative_tolerance == 1e-3
    with pytest.raises(ValueError, match="'run.integrator': must be one of 'adams'"):
        dac.run_simulator_config({"integrator": "euler"})
    with pytest.raises(ValueError, match="RunRecorder: log_period must be > 0"):
        dac.RunRecorder(7, -1.0, True)
    with pytest.raises(ValueError, match="'arm.urdf' = 'nope.urdf' cannot be loaded"):
        dac.load_arm({"urdf": "nope.urdf"})
