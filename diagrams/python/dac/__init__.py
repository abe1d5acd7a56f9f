"""dac: Dynamic Active Constraints, from Python.

The C++ framework and blocks (dac._dac, pybind11) under their C++ names: DiagramBuilder, Diagram,
Context, Simulator, the primitives, LeafSystem for blocks written in Python. Errors are the C++
messages as Python exceptions (ValueError for std::invalid_argument, RuntimeError for the rest,
dac.SimulationError for the Simulator's).
"""

from ._dac import *  # noqa: F401,F403
from ._dac import __doc__ as _cpp_doc  # noqa: F401
from .studies import run_campaign  # noqa: F401
