/// LeafSystem from Python: the C++ blocks' base, and blocks written in Python (a subclass of
/// dac.LeafSystem, as pydrake's): vector input and output ports, continuous state (override
/// DoCalcTimeDerivatives), discrete state, periodic and per-step events; abstract state, input
/// and output ports carrying Python objects (PyValue, internal/bindings.h: each of the Python
/// type of its declaration's model value, checked wherever a value comes in), and unrestricted
/// updates, which may change any state (dac.State); witness functions (a guard, its direction and
/// a publish or unrestricted update), whose crossings the Simulator locates as a C++ block's.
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
  template <class... Args>
  py::object Call(Args&&... args) const {
    py::handle function(function_);
    return function(std::forward<Args>(args)...);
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

  using LeafSystem::DeclareAbstractInputPort;
  using LeafSystem::DeclareAbstractOutputPort;
  using LeafSystem::DeclareAbstractState;
  using LeafSystem::DeclareContinuousState;
  using LeafSystem::DeclareDiscreteState;
  using LeafSystem::DeclareInitializationDiscreteUpdateEvent;
  using LeafSystem::DeclareInitializationPublishEvent;
  using LeafSystem::DeclareInitializationUnrestrictedUpdateEvent;
  using LeafSystem::DeclareNumericParameter;
  using LeafSystem::DeclarePeriodicDiscreteUpdateEvent;
  using LeafSystem::DeclarePeriodicPublishEvent;
  using LeafSystem::DeclarePeriodicUnrestrictedUpdateEvent;
  using LeafSystem::DeclarePerStepDiscreteUpdateEvent;
  using LeafSystem::DeclarePerStepPublishEvent;
  using LeafSystem::DeclarePerStepUnrestrictedUpdateEvent;
  using LeafSystem::DeclareVectorInputPort;
  using LeafSystem::DeclareWitnessFunction;
  using LeafSystem::EvalVectorInput;
  using LeafSystem::Publish;
  using LeafSystem::UnrestrictedUpdate;
  using System::AddInputPort;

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
      case 'a':
        p.abstract_state = true;
        break;
      case 'p':
        p.parameters = true;
        break;
      case 'u':
        p.all_inputs = true;
        break;
      default:
        throw std::invalid_argument("LeafSystem: output '" + port + "' of '" + system.get_name() +
                                    "': depends_on '" + depends_on + "' has '" + std::string(1, c) +
                                    "' (use \"all\" or letters of \"txdapu\": time, continuous "
                                    "state, discrete state, abstract state, parameters, inputs)");
    }
  }
  return p;
}

/// The next state an unrestricted update writes (valid during the callback only), with its
/// block for the messages.
struct StateView {
  systems::State* state;
  const LeafSystem* system;

  void CheckAbstract(int index, const char* function) const {
    if (index < 0 || index >= state->num_abstract_states()) {
      throw py::index_error(std::string("State.") + function + ": '" + system->get_name() +
                            "' has no abstract state " + std::to_string(index) + " (" +
                            std::to_string(state->num_abstract_states()) + ")");
    }
  }
  std::string AbstractName(int index) const {
    return "abstract state " + std::to_string(index) + " of '" + system->get_name() + "'";
  }
};

/// The model value of a Python declaration: the object and its Python type.
PyValue Model(py::handle value) {
  return PyValue(py::reinterpret_borrow<py::object>(value),
                 py::reinterpret_borrow<py::object>(py::type::of(value)));
}

/// An unrestricted update callback calling `callback(context, state)` with the GIL.
systems::UnrestrictedUpdateCallback Unrestricted(Callback callback, const LeafSystem* system) {
  return [callback, system](const Context& context, systems::State* next) {
    py::gil_scoped_acquire gil;
    callback(py::cast(context, py::return_value_policy::reference),
             py::cast(StateView{next, system}));
  };
}

/// A discrete update callback calling `callback(context, discrete_values)` with the GIL.
systems::DiscreteUpdateCallback DiscreteUpdate(Callback callback) {
  return [callback](const Context& context, DiscreteValues* values) {
    py::gil_scoped_acquire gil;
    callback(py::cast(context, py::return_value_policy::reference),
             py::cast(values, py::return_value_policy::reference));
  };
}

/// A publish callback calling `callback(context)` with the GIL.
systems::PublishCallback Publish(Callback callback) {
  return [callback](const Context& context) {
    py::gil_scoped_acquire gil;
    callback(py::cast(context, py::return_value_policy::reference));
  };
}

void BindState(py::module_& m) {
  py::class_<StateView>(m, "State",
                        "The next state an unrestricted update writes (valid during the call "
                        "only): continuous, discrete and abstract.")
      .def(
          "get_mutable_continuous_state",
          [](py::object self) {
            return ViewNumpy(self.cast<StateView&>().state->get_mutable_continuous_state(), self);
          },
          "A writable numpy view of the next continuous state.")
      .def("num_discrete_state_groups",
           [](const StateView& v) { return v.state->get_discrete_state().num_groups(); })
      .def(
          "get_mutable_discrete_state",
          [](py::object self, int group) {
            auto& v = self.cast<StateView&>();
            const int groups = v.state->get_discrete_state().num_groups();
            if (group < 0 || group >= groups) {
              throw py::index_error("State.get_mutable_discrete_state: '" + v.system->get_name() +
                                    "' has no discrete group " + std::to_string(group) + " (" +
                                    std::to_string(groups) + " groups)");
            }
            return ViewNumpy(v.state->get_mutable_discrete_state(group), self);
          },
          py::arg("group") = 0, "A writable numpy view of the next discrete group's vector.")
      .def("num_abstract_states", [](const StateView& v) { return v.state->num_abstract_states(); })
      .def(
          "get_mutable_abstract_state",
          [](const StateView& v, int index) {
            v.CheckAbstract(index, "get_mutable_abstract_state");
            return AbstractToPython(*v.state->abstract_values()[static_cast<size_t>(index)],
                                    v.AbstractName(index));
          },
          py::arg("index"),
          "The next value of abstract state `index`: a copy of the current one, to change in "
          "place or replace with SetAbstractState.")
      .def(
          "SetAbstractState",
          [](const StateView& v, int index, py::handle value) {
            v.CheckAbstract(index, "SetAbstractState");
            systems::AbstractValue& next = *v.state->abstract_values()[static_cast<size_t>(index)];
            const std::string what = "State.SetAbstractState: " + v.AbstractName(index);
            if (next.is_a<PyValue>()) {  // the object itself: the update made it
              CheckPyValueType(next.get_value<PyValue>(), value, what);
              next.get_mutable_value<PyValue>().set(py::reinterpret_borrow<py::object>(value));
            } else {
              next.SetFrom(*AbstractFromPython(value, next, what));
            }
          },
          py::arg("index"), py::arg("value"), "The next value of abstract state `index`.");
}

}  // namespace

void BindLeafSystem(py::module_& m) {
  py::enum_<systems::WitnessDirection>(m, "WitnessDirection")
      .value("kPositiveThenNonPositive", systems::WitnessDirection::kPositiveThenNonPositive)
      .value("kNegativeThenNonNegative", systems::WitnessDirection::kNegativeThenNonNegative)
      .value("kCrossesZero", systems::WitnessDirection::kCrossesZero);
  BindState(m);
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
          "(default), or letters of \"txdapu\" (time, continuous state, discrete state, "
          "abstract state, parameters, inputs): what the output may depend on (an output that does "
          "not name 'u' "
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
            system.DeclarePeriodicDiscreteUpdateEvent(period, offset, DiscreteUpdate(callback));
          },
          py::arg("period"), py::arg("offset"), py::arg("update"),
          "update(context, discrete_values) writes discrete_values.get_mutable_vector(g)[:].")
      .def(
          "DeclarePerStepDiscreteUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePerStepDiscreteUpdateEvent");
            Callback callback(self, std::move(update));
            system.DeclarePerStepDiscreteUpdateEvent(DiscreteUpdate(callback));
          },
          py::arg("update"))
      .def(
          "DeclareInitializationDiscreteUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclareInitializationDiscreteUpdateEvent");
            Callback callback(self, std::move(update));
            system.DeclareInitializationDiscreteUpdateEvent(DiscreteUpdate(callback));
          },
          py::arg("update"))
      .def(
          "DeclarePeriodicPublishEvent",
          [](py::object self, double period, double offset, py::function publish) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePeriodicPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclarePeriodicPublishEvent(period, offset, Publish(callback));
          },
          py::arg("period"), py::arg("offset"), py::arg("publish"))
      .def(
          "DeclarePerStepPublishEvent",
          [](py::object self, py::function publish) {
            PyLeafSystem& system = Writable(self.cast<LeafSystem&>(), "DeclarePerStepPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclarePerStepPublishEvent(Publish(callback));
          },
          py::arg("publish"))
      .def(
          "DeclareInitializationPublishEvent",
          [](py::object self, py::function publish) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclareInitializationPublishEvent");
            Callback callback(self, std::move(publish));
            system.DeclareInitializationPublishEvent(Publish(callback));
          },
          py::arg("publish"))
      .def(
          "DeclareAbstractState",
          [](LeafSystem& self, py::handle model_value) {
            return Writable(self, "DeclareAbstractState")
                .DeclareAbstractState(systems::MakeValue<PyValue>(Model(model_value)));
          },
          py::arg("model_value"),
          "Abstract state holding a Python object of model_value's type, initially a copy of "
          "it. Returns its index.")
      .def(
          "DeclareAbstractInputPort",
          [](LeafSystem& self, std::string name,
             py::handle model_value) -> const systems::InputPort& {
            PyLeafSystem& system = Writable(self, "DeclareAbstractInputPort");
            if (auto typed = RegisteredAbstractFromPython(model_value)) {  // a C++ block's type
              return system.AddInputPort(std::move(name), systems::PortDataType::kAbstract, -1,
                                         std::move(typed));
            }
            return system.DeclareAbstractInputPort<PyValue>(std::move(name), Model(model_value))
                .port();
          },
          py::arg("name"), py::arg("model_value"), py::return_value_policy::reference_internal,
          "An input carrying objects of model_value's type: a bound C++ type (dac.ImplicitField, "
          "dac.PointCloud: connect a C++ block's output of it; EvalAbstractInput returns a copy) "
          "or any Python type (connect a Python block's abstract output of that type); or "
          "FixValue an object.")
      .def(
          "DeclareAbstractOutputPort",
          [](py::object self, std::string name, py::handle model_value, py::function calc,
             const std::string& depends_on) -> const systems::OutputPort& {
            PyLeafSystem& system = Writable(self.cast<LeafSystem&>(), "DeclareAbstractOutputPort");
            Callback callback(self, std::move(calc));
            auto prerequisites = PrerequisitesFrom(depends_on, system, name);
            const LeafSystem* owner = &system;
            const std::string port = name;
            return system
                .DeclareAbstractOutputPort<PyValue>(
                    std::move(name), Model(model_value),
                    [callback, owner, port](const Context& context, PyValue* out) {
                      py::gil_scoped_acquire gil;
                      py::object value =
                          callback.Call(py::cast(context, py::return_value_policy::reference));
                      CheckPyValueType(
                          *out, value,
                          "output '" + port + "' of '" + owner->get_name() + "': calc returned");
                      out->set(std::move(value));
                    },
                    std::move(prerequisites))
                .port();
          },
          py::arg("name"), py::arg("model_value"), py::arg("calc"), py::arg("depends_on") = "all",
          py::return_value_policy::reference_internal,
          "calc(context) returns the output's value, an object of model_value's type (a new "
          "object each call: the port keeps it). depends_on as DeclareVectorOutputPort's.")
      .def(
          "DeclarePeriodicUnrestrictedUpdateEvent",
          [](py::object self, double period, double offset, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePeriodicUnrestrictedUpdateEvent");
            system.DeclarePeriodicUnrestrictedUpdateEvent(
                period, offset, Unrestricted(Callback(self, std::move(update)), &system));
          },
          py::arg("period"), py::arg("offset"), py::arg("update"),
          "update(context, state) writes any of the next state (a dac.State): continuous, "
          "discrete, abstract.")
      .def(
          "DeclarePerStepUnrestrictedUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclarePerStepUnrestrictedUpdateEvent");
            system.DeclarePerStepUnrestrictedUpdateEvent(
                Unrestricted(Callback(self, std::move(update)), &system));
          },
          py::arg("update"))
      .def(
          "DeclareInitializationUnrestrictedUpdateEvent",
          [](py::object self, py::function update) {
            PyLeafSystem& system =
                Writable(self.cast<LeafSystem&>(), "DeclareInitializationUnrestrictedUpdateEvent");
            system.DeclareInitializationUnrestrictedUpdateEvent(
                Unrestricted(Callback(self, std::move(update)), &system));
          },
          py::arg("update"))
      .def(
          "DeclareWitnessFunction",
          [](py::object self, std::string name, systems::WitnessDirection direction,
             py::function guard, py::object publish, py::object unrestricted_update) {
            PyLeafSystem& system = Writable(self.cast<LeafSystem&>(), "DeclareWitnessFunction");
            if (publish.is_none() == unrestricted_update.is_none()) {
              throw std::invalid_argument(
                  "DeclareWitnessFunction: witness '" + name + "' of '" + system.get_name() +
                  "' needs exactly one of publish= and unrestricted_update=");
            }
            Callback witness(self, std::move(guard));
            const LeafSystem* owner = &system;
            systems::EventDeclaration event;
            if (!publish.is_none()) {
              Callback callback(self, publish.cast<py::function>());
              event = PyLeafSystem::Publish(Publish(callback));
            } else {
              event = PyLeafSystem::UnrestrictedUpdate(
                  Unrestricted(Callback(self, unrestricted_update.cast<py::function>()), owner));
            }
            const std::string witness_name = name;
            system.DeclareWitnessFunction(
                std::move(name), direction,
                [witness, owner, witness_name](const Context& context) {
                  py::gil_scoped_acquire gil;
                  py::object w =
                      witness.Call(py::cast(context, py::return_value_policy::reference));
                  if (!py::isinstance<py::float_>(w) && !py::isinstance<py::int_>(w)) {
                    throw py::type_error("witness '" + witness_name + "' of '" + owner->get_name() +
                                         "' returned a " +
                                         std::string(py::str(py::type::of(w).attr("__name__"))) +
                                         ", not a float");
                  }
                  return w.cast<double>();
                },
                std::move(event));
          },
          py::arg("name"), py::arg("direction"), py::arg("guard"), py::arg("publish") = py::none(),
          py::arg("unrestricted_update") = py::none(),
          "guard(context) -> float; at a crossing in `direction` (dac.WitnessDirection) the "
          "Simulator locates (its root finding, as for a C++ block's witness) it runs "
          "publish(context) or unrestricted_update(context, state).")
      .def(
          "EvalAbstractInput",
          [](const LeafSystem& self, const Context& context, int index) {
            if (index < 0 || index >= self.num_input_ports()) {
              throw py::index_error("EvalAbstractInput: '" + self.get_name() + "' has no input " +
                                    std::to_string(index) + " (" +
                                    std::to_string(self.num_input_ports()) + " inputs)");
            }
            const systems::InputPort& port = self.get_input_port(index);
            if (port.get_data_type() == systems::PortDataType::kVector) {
              throw py::type_error("EvalAbstractInput: " + port.description() +
                                   " is a vector port (use EvalVectorInput)");
            }
            return AbstractToPython(port.EvalAbstract(context), port.description());
          },
          py::arg("context"), py::arg("index"),
          "The object at abstract input `index` (the value itself, not a copy: do not change "
          "it in place).")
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
