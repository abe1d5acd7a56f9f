#include "dac/systems/framework/system.h"

#include <stdexcept>

#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/internal/context_builder.h"

namespace dac::systems {

System::~System() = default;

void System::set_name(std::string name) {
  if (parent_ != nullptr) {
    throw std::logic_error("System::set_name('" + name + "'): '" + name_ +
                           "' already belongs to diagram '" + parent_->get_name() + "'");
  }
  name_ = std::move(name);
}

void System::OpenResources(Context* context) const {
  if (context == nullptr || &context->system() != this) {
    throw std::logic_error("System::OpenResources: the context given is not one of '" + name_ +
                           "'");
  }
  std::vector<std::pair<Context*, int>> opened;
  try {
    DoOpenResources(context, &opened);
  } catch (...) {
    for (auto it = opened.rbegin(); it != opened.rend(); ++it) {
      it->first->resources_[static_cast<size_t>(it->second)].reset();
    }
    throw;
  }
}

void System::ThrowNoInputPort(int index) const {
  throw std::out_of_range("System '" + name_ + "' has no input port " + std::to_string(index) +
                          " (it has " + std::to_string(num_input_ports()) + ")");
}

void System::ThrowNoOutputPort(int index) const {
  throw std::out_of_range("System '" + name_ + "' has no output port " + std::to_string(index) +
                          " (it has " + std::to_string(num_output_ports()) + ")");
}

namespace {
template <class Ports>
std::string ListNames(const Ports& ports) {
  std::string names;
  for (const auto& p : ports) names += (names.empty() ? "'" : ", '") + p->get_name() + "'";
  return names.empty() ? "none" : names;
}
}  // namespace

const InputPort& System::GetInputPort(std::string_view name) const {
  for (const auto& p : inputs_) {
    if (p->get_name() == name) return *p;
  }
  throw std::out_of_range("System '" + name_ + "' has no input port '" + std::string(name) +
                          "' (its inputs: " + ListNames(inputs_) + ")");
}

const OutputPort& System::GetOutputPort(std::string_view name) const {
  for (const auto& p : outputs_) {
    if (p->get_name() == name) return *p;
  }
  throw std::out_of_range("System '" + name_ + "' has no output port '" + std::string(name) +
                          "' (its outputs: " + ListNames(outputs_) + ")");
}

bool System::HasInputPort(std::string_view name) const {
  for (const auto& p : inputs_) {
    if (p->get_name() == name) return true;
  }
  return false;
}

bool System::HasOutputPort(std::string_view name) const {
  for (const auto& p : outputs_) {
    if (p->get_name() == name) return true;
  }
  return false;
}

void System::CheckUniquePortName(const std::string& name, bool input) const {
  if (name.empty()) throw std::invalid_argument("System '" + name_ + "': a port needs a name");
  if (input ? HasInputPort(name) : HasOutputPort(name)) {
    throw std::logic_error("System '" + name_ + "' already has an " + (input ? "input" : "output") +
                           " port named '" + name + "'");
  }
}

InputPort& System::AddInputPort(std::string name, PortDataType data_type, int size,
                                std::unique_ptr<AbstractValue> model) {
  CheckUniquePortName(name, true);
  if (data_type == PortDataType::kVector && size < 0) {
    throw std::invalid_argument("System '" + name_ + "': input '" + name + "' has negative size " +
                                std::to_string(size));
  }
  inputs_.push_back(std::make_unique<InputPort>(this, num_input_ports(), std::move(name), data_type,
                                                size, std::move(model)));
  return *inputs_.back();
}

OutputPort& System::AddOutputPort(std::unique_ptr<OutputPort> port) {
  CheckUniquePortName(port->get_name(), false);
  outputs_.push_back(std::move(port));
  return *outputs_.back();
}

bool System::HasAnyDirectFeedthrough() const {
  for (int i = 0; i < num_input_ports(); ++i) {
    for (int o = 0; o < num_output_ports(); ++o) {
      if (HasDirectFeedthrough(i, o)) return true;
    }
  }
  return false;
}

std::unique_ptr<Context> System::CreateDefaultContext() const {
  return internal::ContextBuilder::Build(*this);
}

const Context& System::GetMyContextFromRoot(const Context& root_context) const {
  return GetMyMutableContextFromRoot(const_cast<Context*>(&root_context));
}

Context& System::GetMyMutableContextFromRoot(Context* root_context) const {
  if (&root_context->system() == this) return *root_context;
  if (!root_context->system().is_diagram()) {
    throw std::logic_error("GetMyContextFromRoot: '" + name_ + "' is not inside '" +
                           root_context->system().get_name() + "'");
  }
  const auto& diagram = static_cast<const Diagram&>(root_context->system());
  return diagram.GetMutableSubsystemContext(*this, root_context);
}

std::string System::GetTypeName() const {
  std::string type = NiceTypeName(typeid(*this));
  const auto template_start = type.find('<');
  const auto last_colon = type.rfind("::", template_start);
  if (last_colon != std::string::npos) type = type.substr(last_colon + 2);
  return type;
}

std::string System::GetGraphvizString() const {
  std::string out = "digraph \"" + name_ + "\" {\n";
  out += "  rankdir=LR;\n  node [fontsize=10, fontname=\"Helvetica\"];\n";
  out += "  edge [fontsize=8];\n";
  WriteDotBody(&out, "n");
  out += "}\n";
  return out;
}

}  // namespace dac::systems
