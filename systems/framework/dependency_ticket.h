#pragma once
/// DependencyTicket — what a cache entry (and so an output port) depends on. The context turns
/// these into invalidation lists once, when it is made, so that a change (time, a state group, a
/// parameter, an input) clears exactly the entries that depend on it, with no lookups later.

#include <initializer_list>
#include <vector>

namespace dac::systems {

class InputPort;

struct DependencyTicket {
  enum class Kind {
    kNothing,  ///< a constant
    kTime,
    kContinuousState,
    kDiscreteState,  ///< every discrete group of the system
    kAbstractState,  ///< every abstract state value of the system
    kParameters,     ///< numeric and abstract parameters
    kInput,          ///< one input port (index)
    kInputOnDemand,  ///< one input port, read only by some evaluations (see input_on_demand)
    kAllInputs,
    kCacheEntry,  ///< another cache entry of the same system (index)
    kAllSources,  ///< time, all state, parameters and all inputs (the default)
  };
  Kind kind = Kind::kAllSources;
  int index = -1;

  static DependencyTicket nothing() { return {Kind::kNothing, -1}; }
  static DependencyTicket time() { return {Kind::kTime, -1}; }
  static DependencyTicket xc() { return {Kind::kContinuousState, -1}; }
  static DependencyTicket xd() { return {Kind::kDiscreteState, -1}; }
  static DependencyTicket xa() { return {Kind::kAbstractState, -1}; }
  static DependencyTicket all_state() { return {Kind::kAbstractState, -2}; }
  static DependencyTicket parameters() { return {Kind::kParameters, -1}; }
  static DependencyTicket input(int i) { return {Kind::kInput, i}; }
  /// The port's own index (an InputPortOf<T> handle converts).
  static DependencyTicket input(const InputPort& port);
  /// An input the calc reads only sometimes (a selector reads one of two): it invalidates the
  /// entry like input(), but what feeds it is computed only when the calc evaluates it, not
  /// brought up to date before every recomputation.
  static DependencyTicket input_on_demand(const InputPort& port);
  static DependencyTicket all_inputs() { return {Kind::kAllInputs, -1}; }
  static DependencyTicket cache_entry(int i) { return {Kind::kCacheEntry, i}; }
  static DependencyTicket all_sources() { return {Kind::kAllSources, -1}; }
};

/// A set of tickets, flattened into flags for the context builder.
struct Prerequisites {
  bool time = false;
  bool continuous_state = false;
  bool discrete_state = false;
  bool abstract_state = false;
  bool parameters = false;
  bool all_inputs = false;
  std::vector<int> inputs;
  std::vector<int> on_demand_inputs;  ///< a subset of `inputs`
  std::vector<int> cache_entries;

  Prerequisites() = default;
  Prerequisites(std::initializer_list<DependencyTicket> tickets);
  static Prerequisites AllSources() { return {DependencyTicket::all_sources()}; }
  bool DependsOnInput(int i) const;
  bool ReadsInputOnDemand(int i) const;
};

}  // namespace dac::systems
