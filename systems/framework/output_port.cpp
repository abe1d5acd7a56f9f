#include "dac/systems/framework/output_port.h"

#include <stdexcept>

namespace dac::systems {

void OutputPort::ThrowNotAVector() const {
  throw std::logic_error("OutputPort::Eval: " + description() + " carries " + type_description() +
                         ", not a vector: use Eval<T> or the port's OutputPortOf<T> handle");
}

OutputPort::OutputPort(const System* system, int index, std::string name, const OutputPort& source,
                       int subsystem_index)
    : PortBase(system, index, std::move(name), source.get_data_type(), source.size(),
               source.model_value().Clone(), "output"),
      source_(&source),
      subsystem_index_(subsystem_index) {}

}  // namespace dac::systems
