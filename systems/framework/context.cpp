#include "dac/systems/framework/context.h"

#include <stdexcept>
#include <string>

#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/framework/system.h"

namespace dac::systems {

namespace {
[[noreturn]] void ThrowIndex(const Context& context, const char* what, int index, int count) {
  throw std::out_of_range("Context of '" + context.system().get_name() + "': " + what + " " +
                          std::to_string(index) + " does not exist (it has " +
                          std::to_string(count) + ")");
}
}  // namespace

Context::~Context() = default;

Context& Context::root() {
  Context* node = this;
  while (node->parent_ != nullptr) node = node->parent_;
  return *node;
}
const Context& Context::root() const {
  const Context* node = this;
  while (node->parent_ != nullptr) node = node->parent_;
  return *node;
}

double Context::get_time() const { return tree_->time; }

void Context::SetTime(double time) {
  if (time == tree_->time) return;
  tree_->time = time;
  Invalidate(tree_->time_dependents);
}

Eigen::VectorBlock<const Eigen::VectorXd> Context::get_continuous_state() const {
  const Eigen::VectorXd& all = tree_->continuous_state;
  return all.segment(xc_start_, xc_size_);
}

Eigen::VectorBlock<Eigen::VectorXd> Context::get_mutable_continuous_state() {
  Invalidate(xc_dependents_);
  return tree_->continuous_state.segment(xc_start_, xc_size_);
}

void Context::SetContinuousState(const Eigen::Ref<const Eigen::VectorXd>& xc) {
  if (xc.size() != xc_size_) {
    throw std::invalid_argument("Context::SetContinuousState of '" + system_->get_name() +
                                "': needs size " + std::to_string(xc_size_) + ", was given " +
                                std::to_string(xc.size()));
  }
  get_mutable_continuous_state() = xc;
}

const Eigen::VectorXd& Context::get_discrete_state(int group) const {
  if (group < 0 || group >= num_discrete_state_groups()) {
    ThrowIndex(*this, "discrete state group", group, num_discrete_state_groups());
  }
  return discrete_[static_cast<size_t>(group)];
}

Eigen::VectorXd& Context::get_mutable_discrete_state(int group) {
  if (group < 0 || group >= num_discrete_state_groups()) {
    ThrowIndex(*this, "discrete state group", group, num_discrete_state_groups());
  }
  Invalidate(xd_dependents_);
  return discrete_[static_cast<size_t>(group)];
}

void Context::SetDiscreteState(int group, const Eigen::Ref<const Eigen::VectorXd>& value) {
  Eigen::VectorXd& target = get_mutable_discrete_state(group);
  if (value.size() != target.size()) {
    throw std::invalid_argument("Context::SetDiscreteState of '" + system_->get_name() +
                                "': group " + std::to_string(group) + " has size " +
                                std::to_string(target.size()) + ", was given " +
                                std::to_string(value.size()));
  }
  target = value;
}

const AbstractValue& Context::abstract_state_value(int index) const {
  if (index < 0 || index >= num_abstract_states()) {
    ThrowIndex(*this, "abstract state", index, num_abstract_states());
  }
  return *abstract_[static_cast<size_t>(index)];
}

AbstractValue& Context::mutable_abstract_state_value(int index) {
  if (index < 0 || index >= num_abstract_states()) {
    ThrowIndex(*this, "abstract state", index, num_abstract_states());
  }
  Invalidate(xa_dependents_);
  return *abstract_[static_cast<size_t>(index)];
}

const Eigen::VectorXd& Context::get_numeric_parameter(int index) const {
  if (index < 0 || index >= num_numeric_parameters()) {
    ThrowIndex(*this, "numeric parameter", index, num_numeric_parameters());
  }
  return numeric_parameters_[static_cast<size_t>(index)];
}

Eigen::VectorXd& Context::get_mutable_numeric_parameter(int index) {
  if (index < 0 || index >= num_numeric_parameters()) {
    ThrowIndex(*this, "numeric parameter", index, num_numeric_parameters());
  }
  Invalidate(parameter_dependents_);
  return numeric_parameters_[static_cast<size_t>(index)];
}

const AbstractValue& Context::abstract_parameter_value(int index) const {
  const int n = static_cast<int>(abstract_parameters_.size());
  if (index < 0 || index >= n) ThrowIndex(*this, "abstract parameter", index, n);
  return *abstract_parameters_[static_cast<size_t>(index)];
}

AbstractValue& Context::mutable_abstract_parameter_value(int index) {
  const int n = static_cast<int>(abstract_parameters_.size());
  if (index < 0 || index >= n) ThrowIndex(*this, "abstract parameter", index, n);
  Invalidate(parameter_dependents_);
  return *abstract_parameters_[static_cast<size_t>(index)];
}

void Context::CopyStateTo(State* state) const {
  state->get_mutable_continuous_state() = get_continuous_state();
  auto& groups = state->get_mutable_discrete_state().groups();
  groups.resize(discrete_.size());
  for (size_t g = 0; g < discrete_.size(); ++g) groups[g] = discrete_[g];
  auto& values = state->abstract_values();
  if (values.size() != abstract_.size()) {
    values.clear();
    for (const auto& v : abstract_) values.push_back(v->Clone());
  } else {
    for (size_t i = 0; i < abstract_.size(); ++i) values[i]->SetFrom(*abstract_[i]);
  }
}

void Context::SetStateFrom(const State& state) {
  if (xc_size_ > 0) SetContinuousState(state.get_continuous_state());
  const auto& groups = state.get_discrete_state().groups();
  if (!discrete_.empty()) {
    Invalidate(xd_dependents_);
    for (size_t g = 0; g < discrete_.size(); ++g) discrete_[g] = groups.at(g);
  }
  if (!abstract_.empty()) {
    Invalidate(xa_dependents_);
    for (size_t i = 0; i < abstract_.size(); ++i) {
      abstract_[i]->SetFrom(*state.abstract_values().at(i));
    }
  }
}

void Context::SetTimeStateAndParametersFrom(const Context& other) {
  if (other.system_ != system_) {
    throw std::logic_error("Context::SetTimeStateAndParametersFrom: a context of '" +
                           other.system_->get_name() + "' cannot be copied into one of '" +
                           system_->get_name() + "'");
  }
  if (is_root()) {
    tree_->time = other.tree_->time;
    tree_->continuous_state = other.tree_->continuous_state;
  }
  for (size_t g = 0; g < discrete_.size(); ++g) discrete_[g] = other.discrete_[g];
  for (size_t i = 0; i < abstract_.size(); ++i) abstract_[i]->SetFrom(*other.abstract_[i]);
  for (size_t i = 0; i < numeric_parameters_.size(); ++i) {
    numeric_parameters_[i] = other.numeric_parameters_[i];
  }
  for (size_t i = 0; i < abstract_parameters_.size(); ++i) {
    abstract_parameters_[i]->SetFrom(*other.abstract_parameters_[i]);
  }
  for (size_t i = 0; i < inputs_.size(); ++i) {
    if (other.inputs_[i].owned_fixed)
      FixInputValue(static_cast<int>(i), *other.inputs_[i].owned_fixed);
  }
  for (size_t c = 0; c < children_.size(); ++c) {
    children_[c]->SetTimeStateAndParametersFrom(*other.children_[c]);
  }
  if (is_root()) InvalidateAllCacheEntries();
}

std::unique_ptr<Context> Context::Clone() const {
  if (!is_root()) {
    throw std::logic_error("Context::Clone: only a root context can be cloned (this one is '" +
                           system_->get_name() + "' inside a diagram)");
  }
  std::unique_ptr<Context> copy = system_->CreateDefaultContext();
  copy->SetTimeStateAndParametersFrom(*this);
  return copy;
}

void Context::InvalidateAllCacheEntries() { Invalidate(tree_->all_cache_flags); }

namespace {
template <class Slot>
inline void RunCalc(Slot& slot) {
  if (slot.vector_calc != nullptr) {
    (slot.vector_self->*slot.vector_calc)(*slot.owner, slot.vector_value);
  } else {
    (*slot.calc)(*slot.owner, slot.value.get());
  }
  slot.valid = true;
}
}  // namespace

void Context::RecomputeCacheEntry(CacheSlot& slot) {
  for (CacheSlot* up : slot.upstream) {
    if (!up->valid) RunCalc(*up);
  }
  RunCalc(slot);
}

void Context::FixInputValue(int index, const AbstractValue& value) {
  if (index < 0 || index >= static_cast<int>(inputs_.size())) {
    ThrowIndex(*this, "input port", index, static_cast<int>(inputs_.size()));
  }
  InputSlot& slot = inputs_[static_cast<size_t>(index)];
  if (slot.owned_fixed && slot.owned_fixed->type_info() == value.type_info()) {
    slot.owned_fixed->SetFrom(value);  // no allocation for a value of the same shape
  } else {
    slot.owned_fixed = value.Clone();
    slot.owned_vector = slot.owned_fixed->is_a<Eigen::VectorXd>()
                            ? &slot.owned_fixed->get_mutable_value_unchecked<Eigen::VectorXd>()
                            : nullptr;
  }
  AfterFixedInputChange(slot);
}

void Context::FixInputVector(int index, const Eigen::VectorXd& value) {
  if (index < 0 || index >= static_cast<int>(inputs_.size())) {
    ThrowIndex(*this, "input port", index, static_cast<int>(inputs_.size()));
  }
  InputSlot& slot = inputs_[static_cast<size_t>(index)];
  if (slot.owned_vector != nullptr) {
    *slot.owned_vector = value;  // sized by the port: no allocation
  } else {
    slot.owned_fixed = MakeValue<Eigen::VectorXd>(value);
    slot.owned_vector = &slot.owned_fixed->get_mutable_value_unchecked<Eigen::VectorXd>();
  }
  AfterFixedInputChange(slot);
}

void Context::AfterFixedInputChange(InputSlot& slot) {
  if (slot.fixed != slot.owned_fixed.get()) {
    slot.fixed = slot.owned_fixed.get();
    UpdateVectorView(slot);
  }
  Invalidate(slot.dependents);
  for (auto& [leaf, input] : slot.forwards) {
    InputSlot& target = leaf->inputs_[static_cast<size_t>(input)];
    if (target.fixed == slot.fixed) continue;  // already forwarded, and nothing re-bound it since
    target.fixed = slot.fixed;
    target.source = nullptr;  // slot.dependents already holds the union of theirs
    target.source_slot = nullptr;
    UpdateVectorView(target);
  }
}

void Context::UpdateVectorView(InputSlot& slot) {
  const AbstractValue* value = slot.fixed;
  if (value == nullptr && slot.source_slot != nullptr) value = slot.source_slot->value.get();
  slot.vector = slot.is_vector && value != nullptr && value->is_a<Eigen::VectorXd>()
                    ? &value->get_value_unchecked<Eigen::VectorXd>()
                    : nullptr;
}

bool Context::has_input_value(int index) const {
  const InputSlot& slot = inputs_.at(index);
  return slot.fixed != nullptr || slot.source != nullptr;
}

}  // namespace dac::systems
