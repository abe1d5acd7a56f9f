#include "dac/systems/framework/input_port.h"

#include <stdexcept>

#include "dac/systems/framework/system.h"

namespace dac::systems {

PortBase::PortBase(const System* system, int index, std::string name, PortDataType data_type,
                   int size, std::unique_ptr<AbstractValue> model, const char* kind)
    : system_(system),
      index_(index),
      name_(std::move(name)),
      data_type_(data_type),
      size_(size),
      model_(std::move(model)),
      kind_(kind) {}

std::string PortBase::type_description() const {
  if (data_type_ == PortDataType::kVector) return "vector[" + std::to_string(size_) + "]";
  return model_->type_name();
}

std::string PortBase::description() const {
  return std::string(kind_) + " '" + name_ + "' of '" + system_->get_name() + "'";
}

void PortBase::ThrowWrongContext(const Context& context, const char* function) const {
  throw std::logic_error(std::string(function) + ": " + description() +
                         " was given the context of '" + context.system().get_name() + "'; use " +
                         system_->get_name() +
                         ".GetMyContextFromRoot(root_context) to get its own");
}

const AbstractValue& InputPort::EvalAbstractSlow(const Context& context) const {
  CheckContext(context, "InputPort::Eval");
  if (context.is_diagram()) {
    // A diagram input: its value is whatever feeds the subsystem inputs it was exported from.
    const Context::InputSlot& slot = context.inputs_.at(get_index());
    if (slot.fixed != nullptr) return *slot.fixed;
    throw std::logic_error("InputPort::Eval: " + description() + " (" + type_description() +
                           ") has no value: fix it with FixValue() or connect it");
  }
  const AbstractValue* value = context.EvalInput(get_index());
  if (value == nullptr) {
    throw std::logic_error("InputPort::Eval: " + description() + " (" + type_description() +
                           ") is not connected and has no fixed value");
  }
  return *value;
}

bool InputPort::HasValue(const Context& context) const {
  CheckContext(context, "InputPort::HasValue");
  return context.has_input_value(get_index());
}

void InputPort::FixValue(Context* context, const AbstractValue& value) const {
  CheckContext(*context, "InputPort::FixValue");
  if (value.type_info() != type_info()) {
    throw std::logic_error("InputPort::FixValue: " + description() + " carries " +
                           type_description() + ", was given a " + value.type_name());
  }
  if (get_data_type() == PortDataType::kVector) {
    const auto& v = value.get_value_unchecked<Eigen::VectorXd>();
    if (v.size() != size()) {
      throw std::logic_error("InputPort::FixValue: " + description() + " needs size " +
                             std::to_string(size()) + ", was given size " +
                             std::to_string(v.size()));
    }
  }
  context->FixInputValue(get_index(), value);
}

void InputPort::FixValue(Context* context, const Eigen::VectorXd& value) const {
  if (get_data_type() != PortDataType::kVector) {
    throw std::logic_error("InputPort::FixValue: " + description() + " carries " +
                           type_description() + ", was given a vector");
  }
  CheckContext(*context, "InputPort::FixValue");
  if (value.size() != size()) {
    throw std::logic_error("InputPort::FixValue: " + description() + " needs size " +
                           std::to_string(size()) + ", was given size " +
                           std::to_string(value.size()));
  }
  context->FixInputVector(get_index(), value);
}

void InputPort::ThrowWrongType(const std::string& asked) const {
  throw std::logic_error("InputPort::Eval: " + description() + " carries " + type_description() +
                         ", was asked for a " + asked +
                         " (use Eval<T> with its type, or the port's InputPortOf<T> handle)");
}

}  // namespace dac::systems
