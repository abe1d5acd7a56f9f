/// The framework from Python: System, ports, Context, DiagramBuilder, Diagram (internal/bindings.h:
/// the ownership of systems and contexts).

#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <typeindex>

#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/framework/input_port.h"
#include "dac/systems/framework/output_port.h"
#include "dac/systems/framework/state.h"
#include "internal/bindings.h"

namespace dac::python {

using systems::AbstractValue;
using systems::Context;
using systems::Diagram;
using systems::DiagramBuilder;
using systems::InputPort;
using systems::OutputPort;
using systems::PortDataType;
using systems::System;

py::list OwnedList(py::handle owner) {
  if (py::hasattr(owner, "_dac_systems")) return owner.attr("_dac_systems");
  py::list list;
  owner.attr("_dac_systems") = list;
  return list;
}

py::array_t<double> ToNumpy(const Eigen::Ref<const Eigen::VectorXd>& v) {
  py::array_t<double> out(v.size());
  if (v.size() > 0) std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

py::array_t<double> ViewNumpy(Eigen::Ref<Eigen::VectorXd> v, py::handle base) {
  return py::array_t<double>({v.size()}, {static_cast<py::ssize_t>(sizeof(double))}, v.data(),
                             base);
}

Eigen::VectorXd CheckedVector(const Eigen::Ref<const Eigen::VectorXd>& value, int size,
                              const std::string& what) {
  if (size >= 0 && value.size() != size) {
    throw std::invalid_argument(what + ": expected a vector of size " + std::to_string(size) +
                                ", got size " + std::to_string(value.size()));
  }
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    if (!std::isfinite(value[i])) {
      std::ostringstream os;
      os << what << ": entry [" << i << "] is " << value[i] << " (not finite)";
      throw std::invalid_argument(os.str());
    }
  }
  return value;
}

PyValue::PyValue(py::object value, py::object type)
    : value_(value.release().ptr()), type_(type.release().ptr()) {}

PyValue::PyValue(const PyValue& other) {
  py::gil_scoped_acquire gil;
  value_ = py::module_::import("copy").attr("deepcopy")(other.value()).release().ptr();
  type_ = py::handle(other.type_).inc_ref().ptr();
}

PyValue& PyValue::operator=(const PyValue& other) {
  if (this == &other) return *this;
  py::gil_scoped_acquire gil;
  py::object copy = py::module_::import("copy").attr("deepcopy")(other.value());
  py::handle(value_).dec_ref();
  py::handle(type_).dec_ref();
  value_ = copy.release().ptr();
  type_ = py::handle(other.type_).inc_ref().ptr();
  return *this;
}

PyValue::~PyValue() {
  if (!Py_IsInitialized()) return;  // the interpreter is gone: nothing to release
  py::gil_scoped_acquire gil;
  py::handle(value_).dec_ref();
  py::handle(type_).dec_ref();
}

std::string PyValue::type_name() const { return py::str(py::handle(type_).attr("__name__")); }

void PyValue::set(py::object value) {
  py::handle(value_).dec_ref();
  value_ = value.release().ptr();
}

void CheckPyValueType(const PyValue& expected, py::handle value, const std::string& what) {
  if (!py::isinstance(value, expected.type())) {
    throw py::type_error(what + ": expected a " + expected.type_name() + ", got a " +
                         std::string(py::str(py::type::of(value).attr("__name__"))));
  }
}

namespace {

struct Conversion {
  AbstractConverter to_python;
  AbstractMaker from_python;
};

std::map<std::type_index, Conversion>& Converters() {
  static std::map<std::type_index, Conversion> converters;
  return converters;
}

}  // namespace

void RegisterAbstractConverter(const std::type_info& type, AbstractConverter converter,
                               AbstractMaker maker) {
  Converters()[std::type_index(type)] = {converter, maker};
}

py::object AbstractToPython(const AbstractValue& value, const std::string& what) {
  if (value.is_a<PyValue>()) return value.get_value<PyValue>().value();
  if (value.is_a<Eigen::VectorXd>()) return ToNumpy(value.get_value<Eigen::VectorXd>());
  if (value.is_a<Eigen::MatrixXd>()) return py::cast(value.get_value<Eigen::MatrixXd>());
  if (value.is_a<double>()) return py::float_(value.get_value<double>());
  if (value.is_a<int>()) return py::int_(value.get_value<int>());
  if (value.is_a<bool>()) return py::bool_(value.get_value<bool>());
  if (value.is_a<std::string>()) return py::str(value.get_value<std::string>());
  auto it = Converters().find(std::type_index(value.type_info()));
  if (it != Converters().end()) return it->second.to_python(value);
  throw py::type_error(what + " holds a " + value.type_name() + ", which has no Python conversion");
}

std::unique_ptr<AbstractValue> RegisteredAbstractFromPython(py::handle object) {
  for (const auto& [type, conversion] : Converters()) {
    if (auto value = conversion.from_python(object)) return value;
  }
  return nullptr;
}

std::unique_ptr<AbstractValue> AbstractFromPython(py::handle object, const AbstractValue& model,
                                                  const std::string& what) {
  if (model.is_a<PyValue>()) {
    const PyValue& expected = model.get_value<PyValue>();
    CheckPyValueType(expected, object, what);
    return systems::MakeValue<PyValue>(
        PyValue(py::reinterpret_borrow<py::object>(object),
                py::reinterpret_borrow<py::object>(expected.type())));
  }
  if (model.is_a<Eigen::VectorXd>()) {
    return systems::MakeValue<Eigen::VectorXd>(
        CheckedVector(object.cast<Eigen::VectorXd>(),
                      static_cast<int>(model.get_value<Eigen::VectorXd>().size()), what));
  }
  auto it = Converters().find(std::type_index(model.type_info()));
  if (it != Converters().end()) {
    if (auto value = it->second.from_python(object)) return value;
  }
  throw py::type_error(what + ": expected a " + model.type_name() + ", got a " +
                       std::string(py::str(py::type::of(object).attr("__name__"))));
}

namespace {

template <class Port, class Class>
void BindPortBase(Class& c) {
  c.def("get_name", &Port::get_name)
      .def("get_index", &Port::get_index)
      .def("size", &Port::size)
      .def("get_data_type", &Port::get_data_type)
      .def("type_description", &Port::type_description)
      .def("description", &Port::description)
      .def("get_system", &Port::get_system, py::return_value_policy::reference)
      .def("__repr__", [](const Port& port) {
        return "<" + port.description() + ": " + port.type_description() + ">";
      });
}

}  // namespace

void BindFramework(py::module_& m) {
  py::enum_<PortDataType>(m, "PortDataType")
      .value("kVector", PortDataType::kVector)
      .value("kAbstract", PortDataType::kAbstract);

  py::class_<InputPort> input(m, "InputPort",
                              "A typed input of a system (owned by it; keeps it alive).");
  BindPortBase<InputPort>(input);
  input
      .def(
          "Eval",
          [](const InputPort& port, const Context& context) {
            if (port.get_data_type() == PortDataType::kVector)
              return py::object(ToNumpy(port.Eval(context)));
            return AbstractToPython(port.EvalAbstract(context), port.description());
          },
          py::arg("context"), "The value at this input (a numpy copy for a vector port).")
      .def("HasValue", &InputPort::HasValue, py::arg("context"))
      .def(
          "FixValue",
          [](const InputPort& port, Context* context, py::handle value) {
            const std::string what = "FixValue: " + port.description();
            if (port.get_data_type() == PortDataType::kVector) {
              Eigen::VectorXd vector;
              try {
                vector = value.cast<Eigen::VectorXd>();
              } catch (const py::cast_error&) {
                throw py::type_error(what + ": expected a vector of size " +
                                     std::to_string(port.size()) + ", got a " +
                                     std::string(py::str(py::type::of(value).attr("__name__"))));
              }
              port.FixValue(context, CheckedVector(vector, port.size(), what));
            } else {
              port.FixValue(context, *AbstractFromPython(value, port.model_value(), what));
            }
          },
          py::arg("context"), py::arg("value"),
          "A vector (numpy) for a vector port; for an abstract port an object of its type (a "
          "block written in Python: its declared Python type; a copy is kept).");

  py::class_<OutputPort> output(m, "OutputPort",
                                "A typed output of a system (owned by it; keeps it alive).");
  BindPortBase<OutputPort>(output);
  output.def(
      "Eval",
      [](const OutputPort& port, const Context& context) {
        if (port.get_data_type() == PortDataType::kVector)
          return py::object(ToNumpy(port.Eval(context)));
        return AbstractToPython(port.EvalAbstract(context), port.description());
      },
      py::arg("context"), "The value of this output (a numpy copy for a vector port).");

  py::class_<System>(m, "System", "The base of every block (framework/system.h).")
      .def("get_name", &System::get_name)
      .def(
          "set_name",
          [](py::object self, std::string name) {
            if (!OwnsItsObject<System>(self)) {
              throw std::logic_error("System::set_name: '" + self.cast<System&>().get_name() +
                                     "' already belongs to a builder or diagram; name it before "
                                     "adding it");
            }
            self.cast<System&>().set_name(std::move(name));
          },
          py::arg("name"))
      .def("num_input_ports", &System::num_input_ports)
      .def("num_output_ports", &System::num_output_ports)
      .def(
          "get_input_port",
          [](const System& s, std::optional<int> index) -> const InputPort& {
            if (!index && s.num_input_ports() != 1) {
              throw py::index_error("get_input_port: '" + s.get_name() + "' has " +
                                    std::to_string(s.num_input_ports()) +
                                    " input ports; name the index");
            }
            return s.get_input_port(index.value_or(0));
          },
          py::arg("index") = py::none(), py::return_value_policy::reference_internal,
          "Input `index`; without one, the system's only input.")
      .def(
          "get_output_port",
          [](const System& s, std::optional<int> index) -> const OutputPort& {
            if (!index && s.num_output_ports() != 1) {
              throw py::index_error("get_output_port: '" + s.get_name() + "' has " +
                                    std::to_string(s.num_output_ports()) +
                                    " output ports; name the index");
            }
            return s.get_output_port(index.value_or(0));
          },
          py::arg("index") = py::none(), py::return_value_policy::reference_internal,
          "Output `index`; without one, the system's only output.")
      .def("GetInputPort", &System::GetInputPort, py::arg("name"),
           py::return_value_policy::reference_internal)
      .def("GetOutputPort", &System::GetOutputPort, py::arg("name"),
           py::return_value_policy::reference_internal)
      .def("HasInputPort", &System::HasInputPort, py::arg("name"))
      .def("HasOutputPort", &System::HasOutputPort, py::arg("name"))
      .def("CreateDefaultContext", &System::CreateDefaultContext, py::keep_alive<0, 1>(),
           "A fresh context (keeps the system alive).")
      .def("num_continuous_states", &System::num_continuous_states)
      .def("HasDirectFeedthrough", &System::HasDirectFeedthrough, py::arg("input"),
           py::arg("output"))
      .def("is_diagram", &System::is_diagram)
      .def("GetGraphvizString", &System::GetGraphvizString)
      .def("GetTypeName", &System::GetTypeName)
      .def("get_parent", &System::get_parent, py::return_value_policy::reference)
      .def("GetMyContextFromRoot", &System::GetMyContextFromRoot, py::arg("root_context"),
           py::return_value_policy::reference, py::keep_alive<0, 2>())
      .def("GetMyMutableContextFromRoot", &System::GetMyMutableContextFromRoot,
           py::arg("root_context"), py::return_value_policy::reference, py::keep_alive<0, 2>())
      .def("__repr__",
           [](const System& s) { return "<" + s.GetTypeName() + " '" + s.get_name() + "'>"; });

  py::class_<Diagram, System>(m, "Diagram", py::dynamic_attr(),
                              "Systems connected port to port (framework/diagram.h).")
      .def("num_subsystems", &Diagram::num_subsystems)
      .def("get_subsystem", &Diagram::get_subsystem, py::arg("index"),
           py::return_value_policy::reference_internal)
      .def("GetSubsystemByName", &Diagram::GetSubsystemByName, py::arg("name"),
           py::return_value_policy::reference_internal)
      .def("HasSubsystemNamed", &Diagram::HasSubsystemNamed, py::arg("name"))
      .def("GetSubsystemContext", &Diagram::GetSubsystemContext, py::arg("subsystem"),
           py::arg("context"), py::return_value_policy::reference, py::keep_alive<0, 3>())
      .def("GetMutableSubsystemContext", &Diagram::GetMutableSubsystemContext, py::arg("subsystem"),
           py::arg("context"), py::return_value_policy::reference, py::keep_alive<0, 3>())
      .def("GetLeafSystems", &Diagram::GetLeafSystems, py::return_value_policy::reference_internal);

  py::class_<Context>(m, "Context",
                      "Time, state, parameters and fixed inputs of a system "
                      "(framework/context.h). Getters return numpy copies.")
      .def("get_time", &Context::get_time)
      .def(
          "SetTime",
          [](Context& c, double t) {
            if (!std::isfinite(t))
              throw std::invalid_argument("Context::SetTime: time is not finite");
            c.SetTime(t);
          },
          py::arg("time"))
      .def("is_root", &Context::is_root)
      .def("is_diagram", &Context::is_diagram)
      .def("system", &Context::system, py::return_value_policy::reference)
      .def("num_continuous_states", &Context::num_continuous_states)
      .def("get_continuous_state",
           [](const Context& c) { return ToNumpy(c.get_continuous_state()); })
      .def(
          "SetContinuousState",
          [](Context& c, const Eigen::VectorXd& xc) {
            c.SetContinuousState(
                CheckedVector(xc, c.num_continuous_states(),
                              "Context::SetContinuousState of '" + c.system().get_name() + "'"));
          },
          py::arg("xc"))
      .def("num_discrete_state_groups", &Context::num_discrete_state_groups)
      .def(
          "get_discrete_state",
          [](const Context& c, int group) { return ToNumpy(c.get_discrete_state(group)); },
          py::arg("group") = 0)
      .def(
          "SetDiscreteState",
          [](Context& c, int group, const Eigen::VectorXd& value) {
            const int size = static_cast<int>(c.get_discrete_state(group).size());
            c.SetDiscreteState(
                group, CheckedVector(value, size,
                                     "Context::SetDiscreteState of '" + c.system().get_name() +
                                         "', group " + std::to_string(group)));
          },
          py::arg("group"), py::arg("value"))
      .def("num_abstract_states", &Context::num_abstract_states)
      .def(
          "get_abstract_state",
          [](const Context& c, int index) {
            return AbstractToPython(
                c.abstract_state_value(index),
                "abstract state " + std::to_string(index) + " of '" + c.system().get_name() + "'");
          },
          py::arg("index"))
      .def(
          "SetAbstractState",
          [](Context& c, int index, py::handle value) {
            if (index < 0 || index >= c.num_abstract_states()) {
              throw py::index_error("Context::SetAbstractState: '" + c.system().get_name() +
                                    "' has no abstract state " + std::to_string(index) + " (" +
                                    std::to_string(c.num_abstract_states()) + ")");
            }
            const AbstractValue& model = c.abstract_state_value(index);
            auto v = AbstractFromPython(value, model,
                                        "Context::SetAbstractState: abstract state " +
                                            std::to_string(index) + " of '" +
                                            c.system().get_name() + "'");
            c.mutable_abstract_state_value(index).SetFrom(*v);
          },
          py::arg("index"), py::arg("value"), "Sets abstract state `index` to a copy of value.")
      .def("num_numeric_parameters", &Context::num_numeric_parameters)
      .def(
          "get_numeric_parameter",
          [](const Context& c, int index) { return ToNumpy(c.get_numeric_parameter(index)); },
          py::arg("index"))
      .def(
          "SetNumericParameter",
          [](Context& c, int index, const Eigen::VectorXd& value) {
            Eigen::VectorXd& p = c.get_mutable_numeric_parameter(index);
            p = CheckedVector(value, static_cast<int>(p.size()),
                              "Context::SetNumericParameter of '" + c.system().get_name() +
                                  "', parameter " + std::to_string(index));
          },
          py::arg("index"), py::arg("value"))
      .def("num_subcontexts", &Context::num_subcontexts)
      .def("get_subcontext", &Context::get_mutable_subcontext, py::arg("index"),
           py::return_value_policy::reference_internal)
      .def("Clone", &Context::Clone, py::keep_alive<0, 1>())
      .def("SetTimeStateAndParametersFrom", &Context::SetTimeStateAndParametersFrom,
           py::arg("other"))
      .def("InvalidateAllCacheEntries", &Context::InvalidateAllCacheEntries)
      .def("__repr__", [](const Context& c) {
        std::ostringstream os;
        os << "<Context of '" << c.system().get_name() << "' at t = " << c.get_time() << ">";
        return os.str();
      });

  py::class_<DiagramBuilder>(m, "DiagramBuilder", py::dynamic_attr(),
                             "Adds systems, connects ports, builds a Diagram "
                             "(framework/diagram_builder.h).")
      .def(py::init<>())
      .def(
          "AddSystem",
          [](py::object self, py::object system) {
            if (!py::isinstance<System>(system)) {
              throw py::type_error("DiagramBuilder::AddSystem: expected a dac.System, got " +
                                   std::string(py::str(py::type::of(system).attr("__name__"))));
            }
            auto& builder = self.cast<DiagramBuilder&>();
            const std::string name = system.cast<System&>().get_name();
            builder.AddSystem(TakeFromPython<System>(system, self, "DiagramBuilder::AddSystem",
                                                     "system '" + name + "'"));
            return system;
          },
          py::arg("system"),
          "Takes the system (the builder, then the diagram, owns it); returns it.")
      .def(
          "AddNamedSystem",
          [](py::object self, std::string name, py::object system) {
            system.attr("set_name")(name);
            return self.attr("AddSystem")(system);
          },
          py::arg("name"), py::arg("system"))
      .def(
          "Connect",
          [](DiagramBuilder& b, const OutputPort& source, const InputPort& destination) {
            // Python objects on both ends: the output's Python type must be the input's.
            if (source.model_value().is_a<PyValue>() && destination.model_value().is_a<PyValue>()) {
              const auto& from = source.model_value().get_value<PyValue>();
              const auto& to = destination.model_value().get_value<PyValue>();
              if (!PyObject_IsSubclass(from.type().ptr(), to.type().ptr())) {
                throw py::type_error("DiagramBuilder::Connect: " + source.description() +
                                     " carries a " + from.type_name() + ", " +
                                     destination.description() + " a " + to.type_name());
              }
            }
            b.Connect(source, destination);
          },
          py::arg("source"), py::arg("destination"))
      .def("ExportInput", &DiagramBuilder::ExportInput, py::arg("input"), py::arg("name") = "")
      .def("ConnectToExportedInput", &DiagramBuilder::ConnectToExportedInput,
           py::arg("diagram_input"), py::arg("input"))
      .def("ExportOutput", &DiagramBuilder::ExportOutput, py::arg("output"), py::arg("name") = "")
      .def(
          "FixInput",
          [](DiagramBuilder& b, const InputPort& input, const Eigen::VectorXd& value) {
            b.FixInput(input, CheckedVector(value, input.size(),
                                            "DiagramBuilder::FixInput: " + input.description()));
          },
          py::arg("input"), py::arg("value"))
      .def("IsConnectedOrExported", &DiagramBuilder::IsConnectedOrExported, py::arg("input"))
      .def("num_systems", &DiagramBuilder::num_systems)
      .def(
          "Build",
          [](py::object self, std::string name) {
            std::unique_ptr<Diagram> diagram = self.cast<DiagramBuilder&>().Build(std::move(name));
            py::object result = py::cast(std::move(diagram));
            py::list systems = OwnedList(self);
            for (py::handle system : systems) system.attr("_dac_owner") = result;
            result.attr("_dac_systems") = systems;
            self.attr("_dac_systems") = py::list();
            // The C++ blocks' objects keep the builder alive (TakeFromPython), and so the diagram.
            py::detail::keep_alive_impl(self, result);
            return result;
          },
          py::arg("name") = "diagram",
          "Validates and builds; the diagram owns the systems, the builder is empty afterwards.");
}

}  // namespace dac::python
