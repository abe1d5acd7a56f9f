"""The Python examples (examples/python) run as their README commands say, so that they cannot
rot: each in a process of its own, with short durations, writing into a scratch folder."""

import os
import subprocess
import sys

import pytest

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


def test_campaign_numpy(tmp_path):
    out = run("campaign_numpy.py", "--points", "4", "--duration", "0.5", "--out",
              str(tmp_path / "campaign"))
    assert "4 of 4 runs ok" in out
    assert "Spearman(min_clearance_m, sensor.latency)" in out
    assert (tmp_path / "campaign" / "latency_noise.csv").exists()


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))
