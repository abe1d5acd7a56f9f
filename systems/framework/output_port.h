#pragma once
/// OutputPort — a typed output of a system, computed on demand and cached in the context.
/// A leaf's output is one of its cache entries; a diagram's output forwards a subsystem's.
/// OutputPortOf<T> is the same port with its type known at compile time.

#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "dac/systems/framework/input_port.h"

namespace dac::systems {

class OutputPort final : public PortBase {
 public:
  /// A leaf output backed by cache entry `cache_index`.
  OutputPort(const System* system, int index, std::string name, PortDataType data_type, int size,
             std::unique_ptr<AbstractValue> model, int cache_index)
      : PortBase(system, index, std::move(name), data_type, size, std::move(model), "output"),
        cache_index_(cache_index) {}
  /// A diagram output forwarding `source`, an output of subsystem `subsystem_index`.
  OutputPort(const System* system, int index, std::string name, const OutputPort& source,
             int subsystem_index);

  const AbstractValue& EvalAbstract(const Context& context) const {
    CheckContext(context, "OutputPort::Eval");
    return EvalUnchecked(context);
  }
  /// The value of a vector port; on an abstract port a std::logic_error naming the port.
  const Eigen::VectorXd& Eval(const Context& context) const {
    if (get_data_type() != PortDataType::kVector) [[unlikely]] {
      ThrowNotAVector();
    }
    return EvalAbstract(context).get_value_unchecked<Eigen::VectorXd>();
  }
  template <class T>
  const T& Eval(const Context& context) const {
    return EvalAbstract(context).get_value<T>();
  }

  /// Leaf outputs: the cache entry; -1 for a diagram output.
  int cache_index() const { return cache_index_; }
  /// Diagram outputs: the forwarded port and its subsystem's index.
  const OutputPort* forwarded_port() const { return source_; }
  int forwarded_subsystem() const { return subsystem_index_; }

 private:
  const AbstractValue& EvalUnchecked(const Context& context) const {
    if (cache_index_ >= 0) return context.EvalCacheEntry(cache_index_);
    return source_->EvalUnchecked(context.get_subcontext(subsystem_index_));
  }

  [[noreturn]] void ThrowNotAVector() const;

  int cache_index_ = -1;
  const OutputPort* source_ = nullptr;
  int subsystem_index_ = -1;
};

/// An output port whose value type T is known at compile time: the one handle a block declares,
/// stores and hands out for each output. It converts to `const OutputPort&`; made from a port of
/// another type it throws std::logic_error.
template <class T>
class OutputPortOf {
 public:
  explicit OutputPortOf(const OutputPort& port) : port_(&port) {
    if (port.type_info() != typeid(T)) {
      throw std::logic_error("OutputPortOf<" + NiceTypeName<T>() + ">: " + port.description() +
                             " carries " + port.type_description());
    }
  }
  const OutputPort& port() const { return *port_; }
  operator const OutputPort&() const { return *port_; }  // NOLINT: intended conversion
  const OutputPort* operator->() const { return port_; }
  int get_index() const { return port_->get_index(); }
  const std::string& get_name() const { return port_->get_name(); }
  int size() const { return port_->size(); }
  const T& Eval(const Context& context) const {
    return port_->EvalAbstract(context).template get_value_unchecked<T>();
  }

 private:
  const OutputPort* port_;
};

}  // namespace dac::systems
