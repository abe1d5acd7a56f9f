"""Shared by the Python module's tests (run by ctest: tests/diagrams/python/CMakeLists.txt sets
PYTHONPATH to the build tree's python/ and DAC_PYTHON_TWIN to the C++ twin executable)."""

import os
import subprocess

import pytest


@pytest.fixture
def twin(tmp_path):
    """Runs the C++ twin (python_twin.cpp) of a diagram; returns the prefix of its CSV files."""

    def run(diagram, integrator, duration):
        prefix = str(tmp_path / ("cpp_" + diagram))
        subprocess.run([os.environ["DAC_PYTHON_TWIN"], diagram, integrator, repr(duration), prefix],
                       check=True)
        return prefix

    return run
