#pragma once
/// Events a leaf system declares: what triggers them (periodic, per step, initialization, a
/// witness crossing) and what they do (publish, discrete update, unrestricted update). A system
/// hands its events to a driver through System::GetEvents (a Diagram collects its subsystems'),
/// and the one EventEngine (event_engine.h) runs them for every driver.

#include <functional>
#include <string>
#include <variant>
#include <vector>

namespace dac::systems {

class Context;
class DiscreteValues;
class State;
class System;

enum class EventTrigger { kPeriodic, kPerStep, kInitialization, kWitness };
/// The order is that of EventCallback's alternatives.
enum class EventAction { kPublish, kDiscreteUpdate, kUnrestrictedUpdate };
/// "periodic", "per-step", "initialization", "witness".
const char* ToString(EventTrigger trigger);
/// "publish", "discrete update", "unrestricted update".
const char* ToString(EventAction action);

using PublishCallback = std::function<void(const Context&)>;
using DiscreteUpdateCallback = std::function<void(const Context&, DiscreteValues*)>;
using UnrestrictedUpdateCallback = std::function<void(const Context&, State*)>;
/// An event's one callable; which alternative it holds is the event's action.
using EventCallback =
    std::variant<PublishCallback, DiscreteUpdateCallback, UnrestrictedUpdateCallback>;
/// Whether an event has anything to do at its time: false makes it do nothing (the engine
/// copies and commits no state, so nothing that depends on it is invalidated).
using EventGuard = std::function<bool(const Context&)>;

/// One declared event.
struct EventDeclaration {
  EventTrigger trigger = EventTrigger::kPeriodic;
  double period = 0.0;  ///< periodic only: event times are offset + k·period for integer k
  double offset = 0.0;
  EventCallback callback;
  /// Empty: the event always runs. Else asked first, at the event's time; false: nothing runs.
  EventGuard guard;
  EventAction action() const { return static_cast<EventAction>(callback.index()); }
};

/// Which sign changes of a witness function count as a crossing.
enum class WitnessDirection {
  kPositiveThenNonPositive,  ///< falling through zero
  kNegativeThenNonNegative,  ///< rising through zero
  kCrossesZero,              ///< either way
};

/// A witness function w(context) whose zero crossings the simulator locates (CVODE root finding)
/// and at which it runs the attached event.
struct WitnessDeclaration {
  std::string name;
  WitnessDirection direction = WitnessDirection::kCrossesZero;
  std::function<double(const Context&)> function;
  EventDeclaration event;  ///< trigger is kWitness
};

/// What System::GetEvents hands a driver: every leaf below a system with the context it runs
/// in, and their events and witnesses. Built once by a driver; the pointers stay valid as long
/// as the system and the context do.
struct EventCollection {
  struct Leaf {
    const System* system = nullptr;
    Context* context = nullptr;
  };
  struct Event {
    int leaf = 0;  ///< index into leaves
    const EventDeclaration* declaration = nullptr;
  };
  struct Witness {
    int leaf = 0;
    const WitnessDeclaration* declaration = nullptr;
  };
  std::vector<Leaf> leaves;
  std::vector<Event> events;
  std::vector<Witness> witnesses;
};

}  // namespace dac::systems
