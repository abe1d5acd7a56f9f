#pragma once
/// EventEngine — the one implementation of dac's event semantics. Both drivers run a diagram's
/// events through it: the Simulator between integrator steps (and at witness crossings), the
/// RealtimeExecutor once per tick. It collects the events through System::GetEvents (a Diagram
/// collects its subsystems'), so no driver walks the diagram.
///
///   initialization  RunInitializationEvents(): the unrestricted updates, commit; the discrete
///                   updates, commit; the publishes.
///   periodic        an event (period p, offset o) is due at t_k = o + k·p (integer k, no drift).
///                   RunPeriodicEventsDue() runs, at the context's time t, every event with a due
///                   time t_k ≤ t: unrestricted updates, commit; discrete updates, commit;
///                   publishes. The schedule starts at the first due time ≥ the context's time.
///   event time      the events run with the context's time set to EventTime(t): the earliest
///                   of their due times o + k·p, computed here and only here, when it is t up to
///                   rounding (1e-12 relative) — so a driver that reached t by its own sum (the
///                   executor's t₀ + k·tick, the Simulator's boundary) still runs them at the
///                   same bits; the driver's t is restored after them. A driver that jumped
///                   (below) runs them at t.
///   per step        RunPerStepUpdates() (unrestricted, commit, discrete, commit) before a step,
///                   RunPerStepPublishes() after it.
///   witness         RunWitnessEvents(triggered): the events of the witnesses that crossed, in
///                   the same three phases.
///
/// A phase: every update reads the state from before the phase (updates of one phase never see
/// each other's results), in depth-first subsystem order, and writes a preallocated next-state
/// buffer of its leaf; the buffers are committed to the context when the phase ends.
///
/// Jumps: if the time jumped over several due times of one event (a real-time driver that fell
/// behind), the event runs ONCE at t, the due times it jumped are counted in
/// statistics().skipped_event_times, and its next due time is the first one after t. The
/// Simulator never jumps.
///
/// Errors: an exception from a callback propagates unchanged, after the pending updates of its
/// phase are discarded: the context keeps the state from before that phase. DescribeActiveEvent()
/// then names the event that threw, for the driver's message.
///
/// Allocation: every buffer (each leaf's next-state copies, the list of due events) is made in
/// the constructor; running events allocates nothing beyond what the callbacks allocate.
/// One thread; the system and the context must outlive the engine.

#include <cstdint>
#include <string>
#include <vector>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/event.h"
#include "dac/systems/framework/state.h"
#include "dac/systems/framework/system.h"

namespace dac::systems {

/// Called while an exception is being handled: its what(), or "unknown exception" for one that
/// is not a std::exception. Drivers use it for the message they wrap a callback's exception in.
std::string CurrentExceptionMessage();

struct EventStatistics {
  std::int64_t unrestricted_updates = 0;
  std::int64_t discrete_updates = 0;
  std::int64_t publishes = 0;
  std::int64_t skipped_event_times = 0;  ///< due times jumped over (see the header)
  std::int64_t guarded_skips = 0;        ///< events whose guard had nothing to do (event.h)
};

class EventEngine {
 public:
  /// One periodic event of one leaf.
  struct PeriodicEvent {
    int leaf = 0;
    const EventDeclaration* event = nullptr;
    std::int64_t next_tick = 0;  ///< its next due time is offset + next_tick·period
    double next_time() const {
      return event->offset + static_cast<double>(next_tick) * event->period;
    }
  };

  /// `context` must be a root context of `system`.
  EventEngine(const System& system, Context* context);
  EventEngine(const EventEngine&) = delete;
  EventEngine& operator=(const EventEngine&) = delete;
  ~EventEngine();

  const System& system() const { return system_; }
  Context& context() const { return *context_; }
  /// The leaves, events and witnesses the system handed over.
  const EventCollection& collection() const { return collection_; }
  int num_leaves() const { return static_cast<int>(collection_.leaves.size()); }
  const System& leaf(int index) const { return *collection_.leaves.at(index).system; }
  /// The leaves that declare continuous state, and those that declare witness functions.
  std::vector<const System*> LeavesWithContinuousState() const;
  std::vector<const System*> LeavesWithWitnesses() const;
  /// The leaf whose continuous state holds entry `index` of the root's vector (nullptr if none).
  const System* LeafOfContinuousState(int index) const;
  const std::vector<PeriodicEvent>& periodic_events() const { return periodic_; }
  int num_per_step_events() const { return static_cast<int>(per_step_.size()); }

  /// Schedules each periodic event at its first due time ≥ the context's time.
  void ResetPeriodicSchedule();

  void RunInitializationEvents();
  /// Runs the periodic events due at the context's time. Returns how many ran.
  int RunPeriodicEventsDue();
  void RunPerStepUpdates();
  void RunPerStepPublishes();
  /// Runs the events of the witnesses k with triggered[k] != 0 (num_witnesses() entries).
  void RunWitnessEvents(const int* triggered);
  /// The earliest next due time of the periodic events (+∞ without any).
  double NextPeriodicEventTime() const;
  /// The time the periodic events due at t run at (see "event time" above): the earliest next
  /// due time if it is t up to rounding, else t. The RealtimeExecutor stamps its ticks with it.
  double EventTime(double t) const;

  int num_witnesses() const { return static_cast<int>(collection_.witnesses.size()); }
  const WitnessDeclaration& witness(int k) const {
    return *collection_.witnesses[static_cast<size_t>(k)].declaration;
  }
  double EvaluateWitness(int k) const {
    const EventCollection::Witness& w = collection_.witnesses[static_cast<size_t>(k)];
    return w.declaration->function(*collection_.leaves[static_cast<size_t>(w.leaf)].context);
  }

  /// True if a commit changed state since the last call (the Simulator then restarts its
  /// integrator); clears the flag.
  bool TakeStateChanged() {
    const bool changed = state_changed_;
    state_changed_ = false;
    return changed;
  }

  /// The leaf whose callback is running or threw last (nullptr otherwise), and that event.
  const System* active_leaf() const { return active_leaf_; }
  EventAction active_action() const { return active_action_; }
  EventTrigger active_trigger() const { return active_trigger_; }
  /// e.g. "the periodic discrete update of 'hold' (in 'loop')"; "" when no callback is active.
  std::string DescribeActiveEvent() const;

  const EventStatistics& statistics() const { return stats_; }

 private:
  struct LeafBuffers {
    DiscreteValues next_discrete;
    State next_state;
    bool discrete_pending = false;
    bool state_pending = false;
  };

  void Run(const EventCollection::Event& event);
  void Commit();
  void Discard();
  /// Runs the events of `action` among `events`, then commits; on an exception discards.
  template <class Events, class Get>
  void RunPhase(const Events& events, Get get, EventAction action);
  template <class Events, class Get>
  void RunThreePhases(const Events& events, Get get);

  const System& system_;
  Context* context_;
  EventCollection collection_;
  std::vector<LeafBuffers> buffers_;
  std::vector<EventCollection::Event> initialization_;
  std::vector<EventCollection::Event> per_step_;
  std::vector<PeriodicEvent> periodic_;
  std::vector<EventCollection::Event> witness_events_;  ///< one per witness
  std::vector<EventCollection::Event> due_;             ///< capacity preallocated
  std::vector<int> due_periodic_;                       ///< indices into periodic_
  std::vector<int> touched_;                            ///< leaves with pending updates
  bool state_changed_ = false;
  const System* active_leaf_ = nullptr;
  EventAction active_action_ = EventAction::kPublish;
  EventTrigger active_trigger_ = EventTrigger::kPeriodic;
  EventStatistics stats_;
};

}  // namespace dac::systems
