"""The Python examples (examples/python) run as their README commands say, so that they cannot
rot: each in a process of its own, with short durations, writing into a scratch folder."""

import importlib.util
import os
import subprocess
import sys

import numpy as np
import pytest

import dac

EXAMPLES = os.path.join(os.environ["DAC_SOURCE_DIR"], "examples", "python")


def run(script, *args):
    result = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_flagship_level_set(tmp_path):
    out = run("flagship_level_set.py", "--duration", "5", "--out", str(tmp_path))
    png = tmp_path / "flagship_level_set.png"
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"
    assert "min_clearance_m" in out and "engages 1" in out


def test_hands_on_python_block():
    out = run("hands_on_python_block.py", "--duration", "0.6")
    assert "tool moved" in out and "root crossings 1" in out


def flagship_blocks():
    spec = importlib.util.spec_from_file_location("flagship_blocks",
                                                  os.path.join(EXAMPLES, "flagship_blocks.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("overrides", [
    {"run": {"duration": 5.0}},  # engages near 4 s
    {"run": {"duration": 5.0}, "predicted": True},
    {"run": {"duration": 5.0}, "sensor": {"latency": 0.02}},  # compensated (eq. 15 on it)
    {"run": {"duration": 0.5}, "plant": {"mass_percent": 5, "coulomb_friction": [0.1] * 7,
                                         "torque_noise_sigma": [0.05] * 7, "seed": 2}},
])
def test_flagship_blocks_logs_the_cpp_builders_run_bit_for_bit(overrides):
    fb = flagship_blocks()
    columns, log, switches = fb.run_flagship(fb.scenario_config(overrides))
    cpp = dac.run_experiment("lwr_phantom", overrides)  # BuildLwrPhantom, SimulateExperiment
    assert columns == cpp["columns"]
    assert log.shape == cpp["log"].shape and log.shape[0] > 50
    np.testing.assert_array_equal(log, cpp["log"])
    assert switches == cpp["switches"]
    if overrides["run"]["duration"] > 4.5:
        assert [s[1] for s in switches] == [True]  # the hand brought the tool onto the surface


def test_flagship_blocks_outlives_its_builder_and_names_its_errors():
    fb = flagship_blocks()
    diagram, n, normal = fb.build_flagship(fb.scenario_config())
    import gc
    gc.collect()
    assert n == 7 and list(normal) == [0.0, 0.0, 1.0]
    names = {diagram.get_subsystem(i).get_name() for i in range(diagram.num_subsystems())}
    assert {"robot", "phantom", "true_surface", "surface", "sensor", "field", "controller",
            "torque_hold", "hand"} <= names
    context = diagram.CreateDefaultContext()
    assert diagram.GetOutputPort("engaged").Eval(context)[0] == 0.0
    with pytest.raises(ValueError, match="'sensor.point_dropout' = 0"):
        fb.build_flagship(fb.scenario_config({"sensor": {"latency": 0.02, "point_dropout": 0.1}}))
    with pytest.raises(ValueError, match="compensation: 'margin_gain': must be >= 0"):
        fb.build_flagship(fb.scenario_config({"sensor": {"latency": 0.02},
                                              "compensation": {"margin_gain": -1}}))


def test_flagship_blocks_script(tmp_path):
    out = run("flagship_blocks.py", "--duration", "0.3", "--out", str(tmp_path))
    assert "rows 31" in out and (tmp_path / "flagship_blocks.csv").exists()


def test_campaign_numpy(tmp_path):
    out = run("campaign_numpy.py", "--points", "4", "--duration", "0.5", "--out",
              str(tmp_path / "campaign"))
    assert "4 of 4 runs ok" in out
    assert "Spearman(min_clearance_m, sensor.latency)" in out
    assert (tmp_path / "campaign" / "latency_noise.csv").exists()


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))
