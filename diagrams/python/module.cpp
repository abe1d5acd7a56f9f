/// The extension module dac._dac (the package dac re-exports it): one Bind* per area, in the
/// order their classes depend on each other.

#include "internal/bindings.h"

PYBIND11_MODULE(_dac, m) {
  m.doc() = "dac: Drake-style systems for hands-on robotic surgery (C++ bindings)";
  dac::python::BindFramework(m);
  dac::python::BindLeafSystem(m);
  dac::python::BindAnalysis(m);
  dac::python::BindPrimitives(m);
  dac::python::BindConstraints(m);
  dac::python::BindMultibody(m);
  dac::python::BindControl(m);
  dac::python::BindExperiments(m);
  dac::python::BindPlantEffects(m);
  dac::python::BindVisualization(m);
#if DAC_PYTHON_WITH_VIEWER
  dac::python::BindViewer(m);
#endif
}
