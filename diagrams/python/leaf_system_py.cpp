/// LeafSystem from Python: the C++ blocks' base, and blocks written in Python (a subclass of
/// dac.LeafSystem, as pydrake's): vector input and output ports, continuous state (override
/// DoCalcTimeDerivatives), discrete state, periodic and per-step events.
///
/// A Python block runs inside any diagram and under the Simulator, which releases the GIL:
/// every call into Python takes it back (py::gil_scoped_acquire). The arrays a callback gets to
/// write (an output, the derivatives, a discrete update's vectors) are numpy views of the C++
/// storage, valid during the call only; the values it reads (EvalVectorInput, the state) are
/// copies. The callbacks are kept in the block's `_dac_callbacks` list and C++ holds them without
/// a reference of its own (internal/bindings.h: C++ never holds a strong reference to a Python
/// object).

#include <string>
#include <utility>

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"
#include "internal/bindings.h"

namespace dac::python {

using systems::Context;
using systems::DiscreteValues;
using systems::LeafSystem;
using systems::System;

namespace {

/// Calls a Python callable held by `_dac_callbacks` (a borrowed handle) with the GIL.
class Callback {
 public:
  Callback(py::handle self, py::function function) : function_(function.ptr()) {
    if (!py::hasattr(self, "_dac_callbacks")) self.attr("_dac_callbacks") = py::list();
    self.attr("_dac_callbacks").cast<py::list>().append(function);
  }
  template <class... Args>
  void operator()(Args&&... args) const {
    py::handle function(function_);
    function(std::forward<Args>(args)...);
  }

 private:
  PyObject* function_;  // borrowed: kept alive by the block's _dac_callbacks
};

}  // namespace

/// The trampoline: a LeafSystem whose code is Python's, with the protected declarations public.
class PyLeafSystem : public LeafSystem {
 public:
  PyLeafSystem() = default;

  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override {
    py::gil_scoped_acquire gil;
    py::function override =
        py::get_override(static_cast<const LeafSystem*>(this), "DoCalcTimeDerivatives");
    if (!override) {
      throw std::logic_error("LeafSystem '" + get_name() + "' declares " +
                             std::to_string(num_continuous_states()) +
                             " continuous states but does not define DoCalcTimeDerivatives");
    }
    override(py::cast(context, py::return_value_policy::reference),
             ViewNumpy(derivatives, py::none()));
  }

  using LeafSystem::DeclareContinuousState;
  using LeafSystem::DeclareDiscreteState;
  using LeafSystem::DeclareInitializationDiscreteUpdateEvent;
  using LeafSystem::DeclareInitializationPublishEvent;
  using LeafSystem::DeclareNumericParameter;
  using LeafSystem::DeclarePeriodicDiscreteUpdateEvent;
  using LeafSystem::DeclarePeriodicPublishEvent;
  using LeafSystem::DeclarePerStepDiscreteUpdateEvent;
  using LeafSystem::DeclarePerStepPublishEvent;
  using LeafSystem::DeclareVectorInputPort;
  using LeafSystem::EvalVectorInput;

  template <class Calc>
  const systems::OutputPort& DeclareVectorOutput(std::string name, int size, Calc calc,
                                                 systems::Prerequisites prerequisites) {
    return DeclareVectorOutputPort(std::move(name), size, std::move(calc), std::move(prerequisites))
        .port();
  }
};

namespace {

PyLeafSystem& Writable(LeafSystem& system, const char* function) {
  auto* py_system = dynamic_cast<PyLeafSystem*>(&system);
  if (py_system == nullptr) {
    throw py::type_error(std::string("LeafSystem.") + function + ": '" + system.get_name() +
                         "' is a C++ block (" + system.GetTypeName() +
                         "); only a block written in Python declares ports, state and events");
  }
  return *py_system;
}

systems::Prerequisites PrerequisitesFrom(const std::string& depends_on, const LeafSystem& system,
                                         const std::string& port) {
  if (depends_on == "all") return systems::Prerequisites::AllSources();
  systems::Prerequisites p;
  for (char c : depends_on) {
    switch (c) {
      case 't':
        p.time = true;
        break;
      case 'x':
        p.continuous_state = true;
        break;
      case 'd':
        p.discrete_state = true;
        break;
      case 'p':
        p.parameters = true;
        break;
      case 'u':
        p.all_inputs = true;
        break;
      default:
        throw std::invalid_argument("DeclareVectorOutputPort: output '" + port + "' of '" +
                                    system.get_name() + "': depends_on '" + depends_on + "' has '" +
                                    std::string(1, c) +
                                    "' (use \"all\" or letters of \"txdpu\": time, continuous "
                                    "state, discrete state, parameters, inputs)");
    }
  }
  return p;
}

}  // namespace

void BindLeafSystem(py::module_& m) {
  py::class_<DiscreteValues>(m, "DiscreteValues",
                             "A discrete update's result (valid during the callback only).")
      .def("num_groups", &DiscreteValues::num_groups)
      .def(
          "get_mutable_vector",
          [](py::object self, int group) {
            auto& values = self.cast<DiscreteValues&>();
            if (group < 0 || group >= values.num_groups()) {
              throw py::index_error("DiscreteValues: no group " + std::to_string(group) + " (" +
                                    std::to_string(values.num_groups()) + " groups)");
            }
            return ViewNumpy(values.get_mutable_vector(group), self);
          },
          py::arg("group") = 0, "A writable numpy view of the group's vector.");

  py::class_<LeafSystem, PyLeafSystem, System>(
      m, "LeafSystem",
      "A block that computes. Subclass it in Python: declare ports, state and events in __init__ "
      "(after super().__init__()), and override DoCalcTimeDerivatives(context, derivatives) if it "
      "has continuous state.")
      .def(py::init_alias<>())
      .def("num_discrete_state_groups", &LeafSystem::num_discrete_state_groups)
      .def("num_abstract_states", &LeafSystem::num_abstract_states)
      .def(
          "DeclareVectorInputPort",
          [](LeafSystem& self, std::string name, int size) -> const systems::InputPort& {
            return Writable(self, "DeclareVectorInputPort")
                .DeclareVectorInputPort(std::move(name), size)
                .port();
          },
          py::arg("name"), py::arg("size"), py::return_value_policy::reference_internal)
      .def(
          "DeclareVectorOutputPort",
          [](py::object self, std::string name, int size, py::function calc,
             const std::string& depends_on) -> const systems::OutputPort& {
            PyLeafSystem& system = Writable(self.cast<LeafSystem&>(), "DeclareVectorOutputPort");
            Callback callback(self, std::move(calc));
            auto prerequisites = PrerequisitesFrom(depends_on, system, name);
            return system.DeclareVectorOutput(
                std::move(name), size,
                [callback](const Context& context, Eigen::VectorXd* out) {
                  py::gil_scoped_acquire gil;
                  callback(py::cast(context, py::return_value_policy::reference),
                           ViewNumpy(*out, py::none()));
                },
                std::move(prerequisites));
          },
          py::arg("name"), py::arg("size"), py::arg("calc"), py::arg("depends_on") = "all",
          py::return_value_policy::reference_internal,
          "calc(context, out) writes out[:] (a numpy view of size `size`). depends_on: \"all\" "
          "(default), or letters of \"txdpu\" (time, continuous state, discrete state, "
          "parameters, inputs): what the output may depend on (an output that does not name 'u' "
          "has no direct feedthrough).")
      .def(
          "DeclareContinuousState",
          [](LeafSystem& self, const Eigen::VectorXd& initial) {
            Writable(self, "DeclareContinuousState")
                .DeclareContinuousState(CheckedVector(
                    initial, -1, "DeclareContinuousState of '" + self.get_name() + "'"));
          },
          py::arg("initial_value"))
      .def(
          "DeclareDiscreteState",
          [](LeafSystem& self, const Eigen::VectorXd& initial) {
            return Writable(self, "DeclareDiscreteState")
                .DeclareDiscreteState(CheckedVector(
                    initial, -1, "DeclareDiscreteState of '" + self.get_name() + "'"));
          },
          py::arg("initial_value"), "Returns the group index.")
      .def(
          "DeclareNumericParameter",
          [](LeafSystem& self, const Eigen::VectorXd& value) {
            return Writable(self, "DeclareNumericParameter")
                .DeclareNumericParameter(CheckedVector(
                    value, -1, "DeclareNumericParameter of '" + self.get_name() + "'"));
          },
          py::arg("default_value"))
      .def(
          "DeclarePeriodicDiscreteUpdateEvent",
          [](py::object self, double period, double offset, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePeriodicDiscreteUpdateEvent");
            Callback callback(self, std::move(update));
            system.DeclarePeriodicDiscreteUpdateEvent(
                period, offset, [callback](const Context& context, DiscreteValues* values) {
                  py::gil_scoped_acquire gil;
                  callback(py::cast(context, py::return_value_policy::reference),
                           py::cast(values, py::return_value_policy::reference));
                });
          },
          py::arg("period"), py::arg("offset"), py::arg("update"),
          "update(context, discrete_values) writes discrete_values.get_mutable_vector(g)[:].")
      .def(
          "DeclarePerStepDiscreteUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePerStepDiscreteUpdateEvent");
            Callback callback(self, std::move(update));
            system.DeclarePerStepDiscreteUpdateEvent(
                [callback](const Context& context, DiscreteValues* values) {
                  py::gil_scoped_acquire gil;
                  callback(py::cast(context, py::return_value_policy::reference),
                           py::cast(values, py::return_value_policy::reference));
                });
          },
          py::arg("update"))
      .def(
          "DeclareInitializationDiscreteUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclareInitializationDiscreteUpdateEvent");
            Callback callback(self, std::move(update));
            system.DeclareInitializationDiscreteUpdateEvent(
                [callback](const Context& context, DiscreteValues* values) {
                  py::gil_scoped_acquire gil;
                  callback(py::cast(context, py::return_value_policy::reference),
                           py::cast(values, py::return_value_policy::reference));
                });
          },
          py::arg("update"))
      .def(
          "DeclarePeriodicPublishEvent",
          [](py::object self, double period, double offset, py::function publish) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePeriodicPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclarePeriodicPublishEvent(period, offset, [callback](const Context& context) {
              py::gil_scoped_acquire gil;
              callback(py::cast(context, py::return_value_policy::reference));
            });
          },
          py::arg("period"), py::arg("offset"), py::arg("publish"))
      .def(
          "DeclarePerStepPublishEvent",
          [](py::object self, py::function publish) {
            PyLeafSystem& system = Writable(self.cast<LeafSystem&>(), "DeclarePerStepPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclarePerStepPublishEvent([callback](const Context& context) {
              py::gil_scoped_acquire gil;
              callback(py::cast(context, py::return_value_policy::reference));
            });
          },
          py::arg("publish"))
      .def(
          "DeclareInitializationPublishEvent",
          [](py::object self, py::function publish) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclareInitializationPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclareInitializationPublishEvent([callback](const Context& context) {
              py::gil_scoped_acquire gil;
              callback(py::cast(context, py::return_value_policy::reference));
            });
          },
          py::arg("publish"))
      .def(
          "EvalVectorInput",
          [](const LeafSystem& self, const Context& context, int index) {
            if (index < 0 || index >= self.num_input_ports()) {
              throw py::index_error("EvalVectorInput: '" + self.get_name() + "' has no input " +
                                    std::to_string(index) + " (" +
                                    std::to_string(self.num_input_ports()) + " inputs)");
            }
            return ToNumpy(self.get_input_port(index).Eval(context));
          },
          py::arg("context"), py::arg("index"), "The vector at input `index` (a numpy copy).");
}

}  // namespace dac::python
