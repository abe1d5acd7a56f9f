#include "dac/systems/framework/event.h"

namespace dac::systems {

const char* ToString(EventTrigger trigger) {
  switch (trigger) {
    case EventTrigger::kPeriodic:
      return "periodic";
    case EventTrigger::kPerStep:
      return "per-step";
    case EventTrigger::kInitialization:
      return "initialization";
    case EventTrigger::kWitness:
      return "witness";
  }
  return "?";
}

const char* ToString(EventAction action) {
  switch (action) {
    case EventAction::kPublish:
      return "publish";
    case EventAction::kDiscreteUpdate:
      return "discrete update";
    case EventAction::kUnrestrictedUpdate:
      return "unrestricted update";
  }
  return "?";
}

}  // namespace dac::systems
