#pragma once
/// InputPort — a typed input of a system: a vector of a declared size, or an abstract value of a
/// C++ type. Its value comes from the output it is connected to, or from a value fixed in the
/// context. InputPortOf<T> is the same port with its type known at compile time.

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <typeinfo>

#include <Eigen/Core>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/value.h"

namespace dac::systems {

class System;

enum class PortDataType { kVector, kAbstract };

/// What input and output ports share: owner, index, name, data type, size, model value.
class PortBase {
 public:
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;
  virtual ~PortBase() = default;

  const System& get_system() const { return *system_; }
  int get_index() const { return index_; }
  const std::string& get_name() const { return name_; }
  PortDataType get_data_type() const { return data_type_; }
  /// Vector size, or -1 for an abstract port.
  int size() const { return size_; }
  const std::type_info& type_info() const { return model_->type_info(); }
  const AbstractValue& model_value() const { return *model_; }
  /// e.g. "vector[7]" or "dac::constraints::PointCloud".
  std::string type_description() const;
  /// e.g. "input 'q' of 'plant'".
  std::string description() const;

 protected:
  PortBase(const System* system, int index, std::string name, PortDataType data_type, int size,
           std::unique_ptr<AbstractValue> model, const char* kind);
  /// Throws if `context` is not a context of this port's system.
  void CheckContext(const Context& context, const char* function) const {
    if (&context.system() != system_) ThrowWrongContext(context, function);
  }

 private:
  [[noreturn]] void ThrowWrongContext(const Context& context, const char* function) const;

  const System* system_;
  int index_;
  std::string name_;
  PortDataType data_type_;
  int size_;
  std::unique_ptr<AbstractValue> model_;
  const char* kind_;
};

class InputPort final : public PortBase {
 public:
  InputPort(const System* system, int index, std::string name, PortDataType data_type, int size,
            std::unique_ptr<AbstractValue> model)
      : PortBase(system, index, std::move(name), data_type, size, std::move(model), "input") {}

  /// The value at this input; throws if it is neither connected nor fixed.
  const AbstractValue& EvalAbstract(const Context& context) const {
    if (&context.system() == &get_system() && !context.is_diagram()) {
      if (const AbstractValue* value = context.EvalInput(get_index())) return *value;
    }
    return EvalAbstractSlow(context);
  }
  /// The value of a vector port; on an abstract port a std::logic_error naming the port and its
  /// type (use Eval<T>, or the port's InputPortOf<T> handle).
  const Eigen::VectorXd& Eval(const Context& context) const {
    if (get_data_type() != PortDataType::kVector) [[unlikely]] {
      ThrowWrongType("Eigen::VectorXd");
    }
    return EvalAbstract(context).get_value_unchecked<Eigen::VectorXd>();
  }
  template <class T>
  const T& Eval(const Context& context) const {
    const AbstractValue& value = EvalAbstract(context);
    if (!value.is_a<T>()) ThrowWrongType(NiceTypeName<T>());
    return value.get_value_unchecked<T>();
  }
  bool HasValue(const Context& context) const;

  /// Fixes this input in `context` (a context of this port's system) to a copy of `value`.
  void FixValue(Context* context, const AbstractValue& value) const;
  void FixValue(Context* context, const Eigen::VectorXd& value) const;
  template <class T, std::enable_if_t<!std::is_base_of_v<AbstractValue, T> &&
                                          !std::is_base_of_v<Eigen::EigenBase<T>, T>,
                                      int> = 0>
  void FixValue(Context* context, const T& value) const {
    FixValue(context, Value<T>(value));
  }
  /// Any Eigen vector expression (e.g. Eigen::VectorXd::Zero(n)).
  template <class Derived, std::enable_if_t<!std::is_same_v<Derived, Eigen::VectorXd>, int> = 0>
  void FixValue(Context* context, const Eigen::MatrixBase<Derived>& value) const {
    FixValue(context, Eigen::VectorXd(value));
  }

 private:
  const AbstractValue& EvalAbstractSlow(const Context& context) const;
  [[noreturn]] void ThrowWrongType(const std::string& asked) const;
};

/// An input port whose value type T is known at compile time (T = Eigen::VectorXd for vectors):
/// the one handle a block declares, stores and hands out for each of its inputs. It converts to
/// `const InputPort&` (DiagramBuilder::Connect, DependencyTicket::input). Made from a port of
/// another type it throws std::logic_error, so its Eval needs no check.
template <class T>
class InputPortOf {
 public:
  explicit InputPortOf(const InputPort& port) : port_(&port) {
    if (port.type_info() != typeid(T)) {
      throw std::logic_error("InputPortOf<" + NiceTypeName<T>() + ">: " + port.description() +
                             " carries " + port.type_description());
    }
  }
  const InputPort& port() const { return *port_; }
  operator const InputPort&() const { return *port_; }  // NOLINT: intended conversion
  const InputPort* operator->() const { return port_; }
  int get_index() const { return port_->get_index(); }
  const std::string& get_name() const { return port_->get_name(); }
  int size() const { return port_->size(); }
  const T& Eval(const Context& context) const {
    if constexpr (std::is_same_v<T, Eigen::VectorXd>) {
      if (&context.system() == &port_->get_system()) [[likely]] {
        if (const Eigen::VectorXd* value = context.TryEvalVectorInput(port_->get_index())) {
          return *value;
        }
      }
    }
    return port_->EvalAbstract(context).template get_value_unchecked<T>();
  }
  bool HasValue(const Context& context) const { return port_->HasValue(context); }
  void FixValue(Context* context, const T& value) const { port_->FixValue(context, value); }
  /// Any Eigen vector expression, for a vector port.
  template <
      class Derived, class U = T,
      std::enable_if_t<
          std::is_same_v<U, Eigen::VectorXd> && !std::is_same_v<Derived, Eigen::VectorXd>, int> = 0>
  void FixValue(Context* context, const Eigen::MatrixBase<Derived>& value) const {
    port_->FixValue(context, Eigen::VectorXd(value));
  }

 private:
  const InputPort* port_;
};

}  // namespace dac::systems
