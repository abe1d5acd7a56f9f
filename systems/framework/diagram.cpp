#include "dac/systems/framework/diagram.h"

#include <algorithm>
#include <limits>
#include <set>
#include <stdexcept>

#include "dac/systems/framework/internal/context_builder.h"

namespace dac::systems {

Diagram::~Diagram() = default;

const System& Diagram::GetSubsystemByName(std::string_view name) const {
  for (const auto& s : subsystems_) {
    if (s->get_name() == name) return *s;
  }
  std::string names;
  for (const auto& s : subsystems_) names += (names.empty() ? "'" : ", '") + s->get_name() + "'";
  throw std::out_of_range("Diagram '" + get_name() + "' has no subsystem '" + std::string(name) +
                          "' (it has " + names + ")");
}

bool Diagram::HasSubsystemNamed(std::string_view name) const {
  for (const auto& s : subsystems_) {
    if (s->get_name() == name) return true;
  }
  return false;
}

const Context& Diagram::GetSubsystemContext(const System& subsystem, const Context& context) const {
  return GetMutableSubsystemContext(subsystem, const_cast<Context*>(&context));
}

Context& Diagram::GetMutableSubsystemContext(const System& subsystem, Context* context) const {
  if (&context->system() != this) {
    throw std::logic_error("Diagram::GetSubsystemContext: the context given is of '" +
                           context->system().get_name() + "', not of diagram '" + get_name() + "'");
  }
  bool inside = false;
  for (const System* s = &subsystem; s != nullptr; s = s->get_parent()) {
    if (s->get_parent() == this) {
      inside = true;
      break;
    }
  }
  if (!inside) {
    throw std::logic_error("Diagram::GetSubsystemContext: '" + subsystem.get_name() +
                           "' is not a subsystem of '" + get_name() + "'");
  }
  return Descend(subsystem, context);
}

Context& Diagram::Descend(const System& subsystem, Context* context) const {
  // Down the parent chain from this diagram, without building the path (no allocation).
  const Diagram* parent = subsystem.get_parent();
  Context& parent_context = parent == this ? *context : Descend(*parent, context);
  return parent_context.get_mutable_subcontext(subsystem.get_index_in_parent());
}

void Diagram::CollectLeaves(std::vector<const LeafSystem*>* leaves) const {
  for (const auto& s : subsystems_) {
    if (s->is_diagram()) {
      static_cast<const Diagram&>(*s).CollectLeaves(leaves);
    } else {
      leaves->push_back(static_cast<const LeafSystem*>(s.get()));
    }
  }
}

std::vector<const LeafSystem*> Diagram::GetLeafSystems() const {
  std::vector<const LeafSystem*> leaves;
  CollectLeaves(&leaves);
  return leaves;
}

int Diagram::num_continuous_states() const {
  int n = 0;
  for (const auto& s : subsystems_) n += s->num_continuous_states();
  return n;
}

void Diagram::CheckOwnContext(const Context& context, const char* function) const {
  if (&context.system() != this) {
    throw std::logic_error(std::string("Diagram::") + function + ": the context given is of '" +
                           context.system().get_name() + "', not of diagram '" + get_name() + "'");
  }
}

void Diagram::CalcTimeDerivatives(const Context& context,
                                  Eigen::Ref<Eigen::VectorXd> derivatives) const {
  CheckOwnContext(context, "CalcTimeDerivatives");
  if (derivatives.size() != context.num_continuous_states()) {
    throw std::logic_error("Diagram::CalcTimeDerivatives: '" + get_name() + "' has " +
                           std::to_string(context.num_continuous_states()) +
                           " continuous states, the derivative vector " +
                           std::to_string(derivatives.size()));
  }
  const int start = context.continuous_state_offset();
  for (size_t i = 0; i < subsystems_.size(); ++i) {
    const Context& sub = context.get_subcontext(static_cast<int>(i));
    const int n = sub.num_continuous_states();
    if (n == 0) continue;
    subsystems_[i]->CalcTimeDerivatives(
        sub, derivatives.segment(sub.continuous_state_offset() - start, n));
  }
}

void Diagram::GetEvents(Context* context, EventCollection* events) const {
  CheckOwnContext(*context, "GetEvents");
  for (size_t i = 0; i < subsystems_.size(); ++i) {
    subsystems_[i]->GetEvents(&context->get_mutable_subcontext(static_cast<int>(i)), events);
  }
}

double Diagram::CalcNextUpdateTime(const Context& context) const {
  CheckOwnContext(context, "CalcNextUpdateTime");
  double next = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < subsystems_.size(); ++i) {
    next = std::min(
        next, subsystems_[i]->CalcNextUpdateTime(context.get_subcontext(static_cast<int>(i))));
  }
  return next;
}

void Diagram::ThrowIfAnyInputMissing(const Context& context) const {
  CheckOwnContext(context, "ThrowIfAnyInputMissing");
  for (size_t i = 0; i < subsystems_.size(); ++i) {
    subsystems_[i]->ThrowIfAnyInputMissing(context.get_subcontext(static_cast<int>(i)));
  }
}

void Diagram::DoOpenResources(Context* context,
                              std::vector<std::pair<Context*, int>>* opened) const {
  for (size_t i = 0; i < subsystems_.size(); ++i) {
    subsystems_[i]->DoOpenResources(&context->get_mutable_subcontext(static_cast<int>(i)), opened);
  }
}

void Diagram::CloseResources(Context* context) const {
  CheckOwnContext(*context, "CloseResources");
  for (size_t i = subsystems_.size(); i-- > 0;) {
    subsystems_[i]->CloseResources(&context->get_mutable_subcontext(static_cast<int>(i)));
  }
}

bool Diagram::HasDirectFeedthrough(int input, int output) const {
  get_input_port(input);
  const auto [target_sub, target_out] = exported_outputs_.at(static_cast<size_t>(output));
  // Depth-first over (subsystem, input) nodes reachable from the diagram input.
  std::vector<std::pair<int, int>> stack = exported_inputs_.at(static_cast<size_t>(input));
  std::set<std::pair<int, int>> seen;
  while (!stack.empty()) {
    const auto [sub, in] = stack.back();
    stack.pop_back();
    if (!seen.insert({sub, in}).second) continue;
    const System& system = *subsystems_[static_cast<size_t>(sub)];
    for (int o = 0; o < system.num_output_ports(); ++o) {
      if (!system.HasDirectFeedthrough(in, o)) continue;
      if (sub == target_sub && o == target_out) return true;
      for (const Connection& c : connections_) {
        if (c.source_subsystem == sub && c.source_output == o) {
          stack.emplace_back(c.destination_subsystem, c.destination_input);
        }
      }
    }
  }
  return false;
}

std::unique_ptr<Context> Diagram::AllocateContext(
    const std::shared_ptr<internal::ContextTree>& tree, Context* parent,
    int* next_continuous_index) const {
  std::unique_ptr<Context> node = internal::ContextBuilder::NewNode(*this, tree, parent);
  node->is_diagram_ = true;
  node->xc_start_ = *next_continuous_index;
  for (const auto& s : subsystems_) {
    node->children_.push_back(s->AllocateContext(tree, node.get(), next_continuous_index));
  }
  node->xc_size_ = *next_continuous_index - node->xc_start_;
  return node;
}

namespace {
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

void Diagram::WriteDotBody(std::string* out, const std::string& prefix) const {
  auto child = [&](int s) { return prefix + "_" + std::to_string(s); };
  auto output_end = [&](int s, int o) {
    const System& sys = *subsystems_[static_cast<size_t>(s)];
    return sys.is_diagram() ? child(s) + "_y" + std::to_string(o)
                            : child(s) + ":y" + std::to_string(o);
  };
  auto input_end = [&](int s, int i) {
    const System& sys = *subsystems_[static_cast<size_t>(s)];
    return sys.is_diagram() ? child(s) + "_u" + std::to_string(i)
                            : child(s) + ":u" + std::to_string(i);
  };
  *out += "  subgraph cluster_" + prefix + " {\n  label=" + Quote(get_name()) +
          ";\n  style=rounded;\n  color=gray40;\n";
  for (int i = 0; i < num_input_ports(); ++i) {
    *out += "  " + prefix + "_u" + std::to_string(i) +
            " [shape=cds, label=" + Quote(get_input_port(i).get_name()) + "];\n";
  }
  for (int o = 0; o < num_output_ports(); ++o) {
    *out += "  " + prefix + "_y" + std::to_string(o) +
            " [shape=cds, label=" + Quote(get_output_port(o).get_name()) + "];\n";
  }
  for (int s = 0; s < num_subsystems(); ++s) {
    subsystems_[static_cast<size_t>(s)]->WriteDotBody(out, child(s));
  }
  for (const Connection& c : connections_) {
    *out += "  " + output_end(c.source_subsystem, c.source_output) + " -> " +
            input_end(c.destination_subsystem, c.destination_input) + ";\n";
  }
  for (int i = 0; i < num_input_ports(); ++i) {
    for (const auto& [s, in] : exported_inputs_[static_cast<size_t>(i)]) {
      *out += "  " + prefix + "_u" + std::to_string(i) + " -> " + input_end(s, in) + ";\n";
    }
  }
  for (int o = 0; o < num_output_ports(); ++o) {
    const auto& [s, so] = exported_outputs_[static_cast<size_t>(o)];
    *out += "  " + output_end(s, so) + " -> " + prefix + "_y" + std::to_string(o) + ";\n";
  }
  for (size_t k = 0; k < fixed_inputs_.size(); ++k) {
    const std::string id = prefix + "_fixed" + std::to_string(k);
    *out += "  " + id + " [shape=plaintext, label=\"fixed\"];\n";
    *out += "  " + id + " -> " + input_end(fixed_inputs_[k].subsystem, fixed_inputs_[k].input) +
            " [style=dashed];\n";
  }
  *out += "  }\n";
}

}  // namespace dac::systems
