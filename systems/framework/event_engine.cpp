#include "dac/systems/framework/event_engine.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <variant>

namespace dac::systems {

namespace {

/// Two times closer than this are the same event time (sums of k·period drift by a few ulps).
double Tolerance(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

/// The time events due at a driver's t run at: their earliest due time when t is it up to
/// rounding, else t (a driver that jumped past it).
double SnapToEventTime(double earliest_due, double t) {
  return std::abs(earliest_due - t) <= Tolerance(t) ? earliest_due : t;
}

}  // namespace

std::string CurrentExceptionMessage() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
  }
  return "unknown exception";
}

EventEngine::EventEngine(const System& system, Context* context)
    : system_(system), context_(context) {
  if (context == nullptr) throw std::invalid_argument("EventEngine: the context is null");
  if (&context->system() != &system || !context->is_root()) {
    throw std::invalid_argument("EventEngine: the context given is of '" +
                                context->system().get_name() + "', not a root context of '" +
                                system.get_name() + "'");
  }
  system.GetEvents(context, &collection_);

  buffers_.resize(collection_.leaves.size());
  for (size_t i = 0; i < collection_.leaves.size(); ++i) {
    const Context& leaf = *collection_.leaves[i].context;
    LeafBuffers& b = buffers_[i];
    b.next_discrete.groups().resize(static_cast<size_t>(leaf.num_discrete_state_groups()));
    for (int g = 0; g < leaf.num_discrete_state_groups(); ++g)
      b.next_discrete.groups()[static_cast<size_t>(g)] = leaf.get_discrete_state(g);
    leaf.CopyStateTo(&b.next_state);  // sizes every buffer once
  }
  for (const EventCollection::Event& e : collection_.events) {
    switch (e.declaration->trigger) {
      case EventTrigger::kPeriodic:
        periodic_.push_back({e.leaf, e.declaration, 0});
        break;
      case EventTrigger::kPerStep:
        per_step_.push_back(e);
        break;
      case EventTrigger::kInitialization:
        initialization_.push_back(e);
        break;
      case EventTrigger::kWitness:
        break;
    }
  }
  for (const EventCollection::Witness& w : collection_.witnesses)
    witness_events_.push_back({w.leaf, &w.declaration->event});
  due_.reserve(std::max(periodic_.size(), witness_events_.size()));
  due_periodic_.reserve(periodic_.size());
  touched_.reserve(collection_.leaves.size());
  ResetPeriodicSchedule();
}

EventEngine::~EventEngine() = default;

std::vector<const System*> EventEngine::LeavesWithContinuousState() const {
  std::vector<const System*> out;
  for (const EventCollection::Leaf& leaf : collection_.leaves)
    if (leaf.context->num_continuous_states() > 0) out.push_back(leaf.system);
  return out;
}

std::vector<const System*> EventEngine::LeavesWithWitnesses() const {
  std::vector<const System*> out;
  for (const EventCollection::Witness& w : collection_.witnesses) {
    const System* leaf = collection_.leaves[static_cast<size_t>(w.leaf)].system;
    if (out.empty() || out.back() != leaf) out.push_back(leaf);
  }
  return out;
}

const System* EventEngine::LeafOfContinuousState(int index) const {
  for (const EventCollection::Leaf& leaf : collection_.leaves) {
    const int start = leaf.context->continuous_state_offset();
    if (index >= start && index < start + leaf.context->num_continuous_states()) return leaf.system;
  }
  return nullptr;
}

void EventEngine::ResetPeriodicSchedule() {
  const double t0 = context_->get_time();
  const double tolerance = Tolerance(t0);
  for (PeriodicEvent& pe : periodic_) {
    const EventDeclaration& e = *pe.event;
    pe.next_tick = 0;
    if (e.offset < t0)
      pe.next_tick = static_cast<std::int64_t>(std::ceil((t0 - e.offset) / e.period));
    // The division may round either way: settle on the first k with t_k ≥ t0 (to the tolerance).
    while (pe.next_tick > 0 &&
           e.offset + static_cast<double>(pe.next_tick - 1) * e.period >= t0 - tolerance) {
      --pe.next_tick;
    }
    while (pe.next_time() < t0 - tolerance) ++pe.next_tick;
  }
}

void EventEngine::Run(const EventCollection::Event& event) {
  const int index = event.leaf;
  const EventCollection::Leaf& leaf = collection_.leaves[static_cast<size_t>(index)];
  LeafBuffers& b = buffers_[static_cast<size_t>(index)];
  const EventDeclaration& e = *event.declaration;
  if (e.guard && !e.guard(*leaf.context)) {  // nothing to do at this time: nothing runs
    ++stats_.guarded_skips;
    return;
  }
  active_leaf_ = leaf.system;
  active_action_ = e.action();
  active_trigger_ = e.trigger;
  if (const auto* update = std::get_if<UnrestrictedUpdateCallback>(&e.callback)) {
    if (!b.state_pending && !b.discrete_pending) touched_.push_back(index);
    if (!b.state_pending) {
      leaf.context->CopyStateTo(&b.next_state);
      b.state_pending = true;
    }
    (*update)(*leaf.context, &b.next_state);
    ++stats_.unrestricted_updates;
  } else if (const auto* discrete = std::get_if<DiscreteUpdateCallback>(&e.callback)) {
    if (!b.state_pending && !b.discrete_pending) touched_.push_back(index);
    if (!b.discrete_pending) {
      auto& groups = b.next_discrete.groups();
      for (int g = 0; g < leaf.context->num_discrete_state_groups(); ++g)
        groups[static_cast<size_t>(g)] = leaf.context->get_discrete_state(g);
      b.discrete_pending = true;
    }
    (*discrete)(*leaf.context, &b.next_discrete);
    ++stats_.discrete_updates;
  } else {
    std::get<PublishCallback>(e.callback)(*leaf.context);
    ++stats_.publishes;
  }
  active_leaf_ = nullptr;
}

void EventEngine::Commit() {
  if (!touched_.empty()) state_changed_ = true;
  for (int index : touched_) {
    Context& context = *collection_.leaves[static_cast<size_t>(index)].context;
    LeafBuffers& b = buffers_[static_cast<size_t>(index)];
    if (b.state_pending) {
      context.SetStateFrom(b.next_state);
      b.state_pending = false;
    }
    if (b.discrete_pending) {
      const auto& groups = b.next_discrete.groups();
      for (int g = 0; g < context.num_discrete_state_groups(); ++g)
        context.get_mutable_discrete_state(g) = groups[static_cast<size_t>(g)];
      b.discrete_pending = false;
    }
  }
  touched_.clear();
}

void EventEngine::Discard() {
  for (int index : touched_) {
    LeafBuffers& b = buffers_[static_cast<size_t>(index)];
    b.state_pending = false;
    b.discrete_pending = false;
  }
  touched_.clear();
}

template <class Events, class Get>
void EventEngine::RunPhase(const Events& events, Get get, EventAction action) {
  try {
    for (const auto& item : events) {
      const EventCollection::Event& e = get(item);
      if (e.declaration->action() == action) Run(e);
    }
  } catch (...) {
    Discard();
    throw;
  }
  Commit();
}

template <class Events, class Get>
void EventEngine::RunThreePhases(const Events& events, Get get) {
  RunPhase(events, get, EventAction::kUnrestrictedUpdate);
  RunPhase(events, get, EventAction::kDiscreteUpdate);
  RunPhase(events, get, EventAction::kPublish);
}

namespace {
const EventCollection::Event& Self(const EventCollection::Event& e) { return e; }
}  // namespace

void EventEngine::RunInitializationEvents() {
  if (!initialization_.empty()) RunThreePhases(initialization_, Self);
}

int EventEngine::RunPeriodicEventsDue() {
  const double t = context_->get_time();
  const double tolerance = Tolerance(t);
  due_.clear();
  due_periodic_.clear();
  double earliest = std::numeric_limits<double>::infinity();  // of the due times
  for (size_t k = 0; k < periodic_.size(); ++k) {
    const double due = periodic_[k].next_time();
    if (due <= t + tolerance) {
      due_.push_back({periodic_[k].leaf, periodic_[k].event});
      due_periodic_.push_back(static_cast<int>(k));
      earliest = std::min(earliest, due);
    }
  }
  if (due_.empty()) return 0;
  // The events' own time (the earliest of their due times), when t is it up to rounding; the
  // driver's t is restored after them, also when a callback throws.
  const double event_time = SnapToEventTime(earliest, t);
  if (event_time == t) {
    RunThreePhases(due_, Self);
  } else {
    context_->SetTime(event_time);
    try {
      RunThreePhases(due_, Self);
    } catch (...) {
      context_->SetTime(t);
      throw;
    }
    context_->SetTime(t);
  }
  for (int k : due_periodic_) {
    PeriodicEvent& e = periodic_[static_cast<size_t>(k)];
    ++e.next_tick;
    while (e.next_time() <= t + tolerance) {
      ++e.next_tick;
      ++stats_.skipped_event_times;
    }
  }
  return static_cast<int>(due_.size());
}

void EventEngine::RunPerStepUpdates() {
  if (per_step_.empty()) return;
  RunPhase(per_step_, Self, EventAction::kUnrestrictedUpdate);
  RunPhase(per_step_, Self, EventAction::kDiscreteUpdate);
}

void EventEngine::RunPerStepPublishes() {
  if (per_step_.empty()) return;
  RunPhase(per_step_, Self, EventAction::kPublish);
}

void EventEngine::RunWitnessEvents(const int* triggered) {
  due_.clear();
  for (size_t k = 0; k < witness_events_.size(); ++k)
    if (triggered[k] != 0) due_.push_back(witness_events_[k]);
  if (!due_.empty()) RunThreePhases(due_, Self);
}

double EventEngine::NextPeriodicEventTime() const {
  double next = std::numeric_limits<double>::infinity();
  for (const PeriodicEvent& e : periodic_) next = std::min(next, e.next_time());
  return next;
}

double EventEngine::EventTime(double t) const {
  return SnapToEventTime(NextPeriodicEventTime(), t);
}

std::string EventEngine::DescribeActiveEvent() const {
  if (active_leaf_ == nullptr) return "";
  return std::string("the ") + ToString(active_trigger_) + " " + ToString(active_action_) +
         " of '" + active_leaf_->get_name() + "' (in '" + system_.get_name() + "')";
}

}  // namespace dac::systems
