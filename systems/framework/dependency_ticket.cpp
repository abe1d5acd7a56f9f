#include "dac/systems/framework/dependency_ticket.h"

#include <algorithm>

#include "dac/systems/framework/input_port.h"

namespace dac::systems {

DependencyTicket DependencyTicket::input(const InputPort& port) {
  return {Kind::kInput, port.get_index()};
}

DependencyTicket DependencyTicket::input_on_demand(const InputPort& port) {
  return {Kind::kInputOnDemand, port.get_index()};
}

Prerequisites::Prerequisites(std::initializer_list<DependencyTicket> tickets) {
  using Kind = DependencyTicket::Kind;
  for (const DependencyTicket& t : tickets) {
    switch (t.kind) {
      case Kind::kNothing:
        break;
      case Kind::kTime:
        time = true;
        break;
      case Kind::kContinuousState:
        continuous_state = true;
        break;
      case Kind::kDiscreteState:
        discrete_state = true;
        break;
      case Kind::kAbstractState:
        abstract_state = true;
        if (t.index == -2) continuous_state = discrete_state = true;  // all_state()
        break;
      case Kind::kParameters:
        parameters = true;
        break;
      case Kind::kInput:
        inputs.push_back(t.index);
        break;
      case Kind::kInputOnDemand:
        inputs.push_back(t.index);
        on_demand_inputs.push_back(t.index);
        break;
      case Kind::kAllInputs:
        all_inputs = true;
        break;
      case Kind::kCacheEntry:
        cache_entries.push_back(t.index);
        break;
      case Kind::kAllSources:
        time = continuous_state = discrete_state = abstract_state = parameters = all_inputs = true;
        break;
    }
  }
}

bool Prerequisites::ReadsInputOnDemand(int i) const {
  return std::find(on_demand_inputs.begin(), on_demand_inputs.end(), i) != on_demand_inputs.end();
}

bool Prerequisites::DependsOnInput(int i) const {
  return all_inputs || std::find(inputs.begin(), inputs.end(), i) != inputs.end();
}

}  // namespace dac::systems
