#include "dac/systems/framework/diagram_builder.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>

namespace dac::systems {

DiagramBuilder::~DiagramBuilder() = default;

void DiagramBuilder::AddSystemImpl(std::unique_ptr<System> system) {
  if (system == nullptr) throw std::invalid_argument("DiagramBuilder::AddSystem: null system");
  if (system->get_parent() != nullptr) {
    throw std::logic_error("DiagramBuilder::AddSystem: '" + system->get_name() +
                           "' already belongs to diagram '" + system->get_parent()->get_name() +
                           "'");
  }
  if (system->get_name().empty()) {
    system->set_name(system->GetTypeName() + "_" + std::to_string(systems_.size()));
  }
  for (const auto& s : systems_) {
    if (s->get_name() == system->get_name()) {
      throw std::logic_error("DiagramBuilder::AddSystem: a system named '" + system->get_name() +
                             "' was already added; names must be unique in a diagram");
    }
  }
  systems_.push_back(std::move(system));
}

int DiagramBuilder::IndexOf(const System& system, const char* function,
                            const std::string& what) const {
  for (size_t i = 0; i < systems_.size(); ++i) {
    if (systems_[i].get() == &system) return static_cast<int>(i);
  }
  throw std::logic_error(std::string(function) + ": " + what + " belongs to '" + system.get_name() +
                         "', which was not added to this builder");
}

void DiagramBuilder::CheckInputFree(const InputPort& input, const char* function) const {
  const int d = IndexOf(input.get_system(), function, input.description());
  for (const auto& c : connections_) {
    if (c.destination_subsystem == d && c.destination_input == input.get_index()) {
      const System& src = *systems_[static_cast<size_t>(c.source_subsystem)];
      throw std::logic_error(std::string(function) + ": " + input.description() +
                             " is already connected (to " +
                             src.get_output_port(c.source_output).description() + ")");
    }
  }
  for (const auto& e : exported_inputs_) {
    for (const auto& [s, i] : e.targets) {
      if (s == d && i == input.get_index()) {
        throw std::logic_error(std::string(function) + ": " + input.description() +
                               " is already fed by exported diagram input '" + e.name + "'");
      }
    }
  }
  for (const auto& f : fixed_) {
    if (f.subsystem == d && f.input == input.get_index()) {
      throw std::logic_error(std::string(function) + ": " + input.description() +
                             " already has a fixed value");
    }
  }
}

namespace {
void CheckCompatible(const char* function, const PortBase& source, const PortBase& destination) {
  const bool source_vector = source.get_data_type() == PortDataType::kVector;
  const bool destination_vector = destination.get_data_type() == PortDataType::kVector;
  if (source_vector != destination_vector) {
    throw std::logic_error(std::string(function) + ": " + source.description() + " is " +
                           (source_vector ? "a " : "abstract (") + source.type_description() +
                           (source_vector ? "" : ")") + ", " + destination.description() + " is " +
                           (destination_vector ? "a " : "abstract (") +
                           destination.type_description() + (destination_vector ? "" : ")") +
                           ": a vector port connects only to a vector port");
  }
  if (source_vector && source.size() != destination.size()) {
    throw std::logic_error(std::string(function) + ": " + source.description() + " has size " +
                           std::to_string(source.size()) + ", " + destination.description() +
                           " needs size " + std::to_string(destination.size()));
  }
  if (!source_vector && source.type_info() != destination.type_info()) {
    throw std::logic_error(std::string(function) + ": " + source.description() + " carries " +
                           source.type_description() + ", " + destination.description() +
                           " needs " + destination.type_description());
  }
}
}  // namespace

void DiagramBuilder::Connect(const OutputPort& source, const InputPort& destination) {
  const char* fn = "DiagramBuilder::Connect";
  const int s = IndexOf(source.get_system(), fn, source.description());
  const int d = IndexOf(destination.get_system(), fn, destination.description());
  CheckCompatible(fn, source, destination);
  CheckInputFree(destination, fn);
  connections_.push_back({s, source.get_index(), d, destination.get_index()});
}

int DiagramBuilder::ExportInput(const InputPort& input, std::string name) {
  const char* fn = "DiagramBuilder::ExportInput";
  const int d = IndexOf(input.get_system(), fn, input.description());
  CheckInputFree(input, fn);
  if (name.empty()) name = input.get_system().get_name() + "_" + input.get_name();
  for (const auto& e : exported_inputs_) {
    if (e.name == name) {
      throw std::logic_error(std::string(fn) + ": the diagram already has an input named '" + name +
                             "'; use ConnectToExportedInput to feed several inputs");
    }
  }
  exported_inputs_.push_back({name, {{d, input.get_index()}}});
  return static_cast<int>(exported_inputs_.size()) - 1;
}

void DiagramBuilder::ConnectToExportedInput(int diagram_input, const InputPort& input) {
  const char* fn = "DiagramBuilder::ConnectToExportedInput";
  if (diagram_input < 0 || diagram_input >= static_cast<int>(exported_inputs_.size())) {
    throw std::out_of_range(std::string(fn) + ": no exported input " +
                            std::to_string(diagram_input));
  }
  const int d = IndexOf(input.get_system(), fn, input.description());
  CheckInputFree(input, fn);
  const auto& [s0, i0] = exported_inputs_[static_cast<size_t>(diagram_input)].targets.front();
  CheckCompatible(fn, systems_[static_cast<size_t>(s0)]->get_input_port(i0), input);
  exported_inputs_[static_cast<size_t>(diagram_input)].targets.emplace_back(d, input.get_index());
}

int DiagramBuilder::ExportOutput(const OutputPort& output, std::string name) {
  const char* fn = "DiagramBuilder::ExportOutput";
  const int s = IndexOf(output.get_system(), fn, output.description());
  if (name.empty()) name = output.get_system().get_name() + "_" + output.get_name();
  for (const auto& e : exported_outputs_) {
    if (e.name == name) {
      throw std::logic_error(std::string(fn) + ": the diagram already has an output named '" +
                             name + "'");
    }
  }
  exported_outputs_.push_back({name, s, output.get_index()});
  return static_cast<int>(exported_outputs_.size()) - 1;
}

const OutputPort* DiagramBuilder::FindExportedOutput(std::string_view name) const {
  for (const auto& e : exported_outputs_) {
    if (e.name == name)
      return &systems_[static_cast<std::size_t>(e.subsystem)]->get_output_port(e.output);
  }
  return nullptr;
}

void DiagramBuilder::FixInput(const InputPort& input, const AbstractValue& value) {
  const char* fn = "DiagramBuilder::FixInput";
  const int d = IndexOf(input.get_system(), fn, input.description());
  CheckInputFree(input, fn);
  if (value.type_info() != input.type_info()) {
    throw std::logic_error(std::string(fn) + ": " + input.description() + " needs " +
                           input.type_description() + ", was given a " + value.type_name());
  }
  if (input.get_data_type() == PortDataType::kVector &&
      value.get_value<Eigen::VectorXd>().size() != input.size()) {
    throw std::logic_error(std::string(fn) + ": " + input.description() + " needs size " +
                           std::to_string(input.size()) + ", was given size " +
                           std::to_string(value.get_value<Eigen::VectorXd>().size()));
  }
  fixed_.push_back({d, input.get_index(), value.Clone()});
}

void DiagramBuilder::FixInput(const InputPort& input, const Eigen::VectorXd& value) {
  FixInput(input, Value<Eigen::VectorXd>(value));
}

bool DiagramBuilder::IsConnectedOrExported(const InputPort& input) const {
  try {
    CheckInputFree(input, "");
    return false;
  } catch (const std::logic_error&) {
    return true;
  }
}

void DiagramBuilder::CheckNoAlgebraicLoop(const std::string& name) const {
  // Nodes: (system, port, is_output). Edges: input → output of the same system when it feeds
  // through; output → input along a connection.
  using Node = std::tuple<int, int, bool>;
  std::map<Node, std::vector<Node>> edges;
  for (const auto& c : connections_) {
    edges[{c.source_subsystem, c.source_output, true}].push_back(
        {c.destination_subsystem, c.destination_input, false});
  }
  for (size_t s = 0; s < systems_.size(); ++s) {
    const System& sys = *systems_[s];
    for (int i = 0; i < sys.num_input_ports(); ++i) {
      for (int o = 0; o < sys.num_output_ports(); ++o) {
        if (sys.HasDirectFeedthrough(i, o)) {
          edges[{static_cast<int>(s), i, false}].push_back({static_cast<int>(s), o, true});
        }
      }
    }
  }
  auto describe = [&](const Node& n) {
    const System& sys = *systems_[static_cast<size_t>(std::get<0>(n))];
    return std::get<2>(n) ? sys.get_output_port(std::get<1>(n)).description()
                          : sys.get_input_port(std::get<1>(n)).description();
  };
  std::map<Node, int> color;  // 0 white, 1 on stack, 2 done
  std::vector<Node> stack;
  std::function<void(const Node&)> visit = [&](const Node& n) {
    color[n] = 1;
    stack.push_back(n);
    for (const Node& next : edges[n]) {
      if (color[next] == 1) {
        auto it = std::find(stack.begin(), stack.end(), next);
        std::string cycle;
        for (; it != stack.end(); ++it) cycle += describe(*it) + " -> ";
        cycle += describe(next);
        throw std::logic_error(
            "DiagramBuilder::Build('" + name +
            "'): algebraic loop (every hop feeds through without delay): " + cycle +
            ". Break it with state, e.g. a ZeroOrderHold or an Integrator");
      }
      if (color[next] == 0) visit(next);
    }
    stack.pop_back();
    color[n] = 2;
  };
  for (const auto& [node, targets] : edges) {
    if (color[node] == 0) visit(node);
  }
}

std::unique_ptr<Diagram> DiagramBuilder::Build(std::string name) {
  std::unique_ptr<Diagram> diagram(new Diagram());
  diagram->set_name(std::move(name));
  BuildInto(diagram.get());
  return diagram;
}

void DiagramBuilder::BuildInto(Diagram* diagram) {
  if (diagram == nullptr) throw std::invalid_argument("DiagramBuilder::BuildInto: null diagram");
  const std::string name = diagram->get_name();
  const std::string fn = "DiagramBuilder::Build('" + name + "')";
  if (diagram->num_subsystems() > 0 || diagram->num_input_ports() > 0 ||
      diagram->num_output_ports() > 0) {
    throw std::logic_error(fn + ": the diagram is already built");
  }
  if (systems_.empty()) throw std::logic_error(fn + ": the builder has no systems");
  std::set<std::string> names;
  for (const auto& s : systems_) {
    if (!names.insert(s->get_name()).second) {
      throw std::logic_error(fn + ": two systems are named '" + s->get_name() + "'");
    }
  }
  std::string unconnected;
  for (const auto& s : systems_) {
    for (int i = 0; i < s->num_input_ports(); ++i) {
      const InputPort& port = s->get_input_port(i);
      if (!IsConnectedOrExported(port)) {
        unconnected += "\n  " + port.description() + " (" + port.type_description() + ")";
      }
    }
  }
  if (!unconnected.empty()) {
    throw std::logic_error(
        fn + ": inputs with no source (connect, export or FixInput them):" + unconnected);
  }
  CheckNoAlgebraicLoop(name);

  for (size_t i = 0; i < systems_.size(); ++i) {
    systems_[i]->parent_ = diagram;
    systems_[i]->index_in_parent_ = static_cast<int>(i);
  }
  diagram->subsystems_ = std::move(systems_);
  diagram->connections_ = std::move(connections_);
  for (auto& e : exported_inputs_) {
    const auto& [s, i] = e.targets.front();
    const InputPort& port = diagram->subsystems_[static_cast<size_t>(s)]->get_input_port(i);
    diagram->AddInputPort(e.name, port.get_data_type(), port.size(), port.model_value().Clone());
    diagram->exported_inputs_.push_back(std::move(e.targets));
  }
  for (auto& e : exported_outputs_) {
    const OutputPort& source =
        diagram->subsystems_[static_cast<size_t>(e.subsystem)]->get_output_port(e.output);
    diagram->AddOutputPort(std::make_unique<OutputPort>(diagram, diagram->num_output_ports(),
                                                        e.name, source, e.subsystem));
    diagram->exported_outputs_.emplace_back(e.subsystem, e.output);
  }
  for (auto& f : fixed_) {
    diagram->fixed_inputs_.push_back({f.subsystem, f.input, std::move(f.value)});
  }
  systems_.clear();
  connections_.clear();
  exported_inputs_.clear();
  exported_outputs_.clear();
  fixed_.clear();
}

}  // namespace dac::systems
