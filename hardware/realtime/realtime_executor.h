#pragma once
/// RealtimeExecutor — steps a discrete-time System (a built Diagram, typically with the FriRobot
/// block in place of the simulated plant) and its Context in real time, one tick at a time.
///
///   tick k   context time t_k = t_0 + k·period (t_0 = the context's time at construction, a
///            whole number of ticks: checked), stamped as the due events' own time when they
///            are due (EventEngine::EventTime: o + j·p, the bits the Simulator runs them at);
///            then, through systems::EventEngine (the one engine the Simulator uses too):
///              1. the per-step publishes, which close the previous tick as the Simulator's close
///                 a step (Initialize ran them before the first tick)
///              2. the periodic events due at t_k: unrestricted updates, commit; discrete
///                 updates, commit; publishes
///              3. the per-step updates (unrestricted, commit, discrete, commit)
///              4. the monitor, if set (below)
///            Every event period and offset must be a whole number of ticks (checked). A tick is
///            the executor's step: on a discrete diagram with an event due every tick, the
///            Simulator stops at the same times and runs the same callbacks in the same order
///            (tests/hardware/realtime/event_semantics_equivalence_test.cpp checks it).
///
/// Tick sources (RealtimeExecutorConfig::tick_source):
///   kClock     the executor sleeps with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until
///              the absolute deadline d_k = d_0 + k·period (no drift), d_0 = one period after
///              Run() starts. Wake-up latency = actual wake − d_k.
///   kExternal  no sleeping: the diagram paces itself by blocking inside a tick (FriRobot's
///              "receive" unrestricted update waits for the KRC's measurement, so ticks follow the
///              KRC's clock); with nothing blocking, ticks run back to back (free run: tests and
///              benchmarks). There are no deadlines: overruns and skipped deadlines stay 0 and the
///              "latency" histogram holds the tick-to-tick jitter |measured period − period|.
///
/// Overrun (kClock): when a tick (events and monitor) ends after the next deadline d_{k+1}, it
/// is counted (overruns) and the executor skips to the first deadline still ahead: the deadlines
/// in between are counted (skipped_deadlines) and never run, and time jumps with them (t stays
/// k·period with the deadline's k, so it tracks the wall clock). A periodic event whose due times
/// were jumped over runs once at the next tick (EventEngine statistics().skipped_event_times
/// counts the rest). The tick after an overrun is not run early to catch up.
///
/// Exception in a tick: the executor stops, the updates of the failing phase are discarded (the
/// context holds the state from before it), the thread's scheduling is restored, and Run throws
/// RealtimeExecutorError ("tick k at t = … s: the discrete update of 'leaf' (in 'diagram')
/// threw: …") with the original exception nested (std::throw_with_nested). The executor can be
/// Run again; the next tick is k + 1.
///
/// Stopping: Run(duration) returns after duration/period deadlines (ticks + skipped), or when
/// Stop() was called (from any thread; it takes effect before the next tick; a Stop() before Run()
/// makes that Run return at once), or when the monitor returns kStop. Run clears the request when
/// it returns.
///
/// Real time (RealtimeExecutorConfig::realtime, after libfranka's RealtimeConfig). At the start
/// of Run, on the calling thread: mlockall(MCL_CURRENT | MCL_FUTURE) (kept after Run: the lock is
/// process-wide), SCHED_FIFO at `priority`, pinning to `cpu` (if ≥ 0), and a pre-faulted stack.
///   kEnforce     anything that fails throws RealtimeSetupError naming each failed call and errno
///   kBestEffort  prints ONE warning line on stderr (per executor) naming what failed, continues
///   kIgnore      tries nothing (simulation on a desktop, tests)
/// Scheduling policy and affinity are restored when Run returns. Under AddressSanitizer the
/// memory lock is skipped (its shadow memory is terabytes of reserve) and reported as failed.
///
/// The real-time contract. After the first tick of a diagram (whose blocks may size lazy buffers
/// then), a tick allocates nothing, takes no lock and makes no system call except clock_gettime
/// and clock_nanosleep — provided the blocks' own callbacks and the monitor do the same (the
/// framework primitives do; FriRobot adds its socket calls). All buffers (next-state copies, the
/// histograms) are made in the constructor. Verified by a test that counts operator new and
/// malloc over 10⁴ ticks.
///
/// Statistics (statistics(), and TickInfo per tick for the monitor): ticks, overruns, skipped
/// deadlines, and fixed-bin histograms (bin width and count configurable; values past the last
/// bin land in an overflow count, the exact max is kept) of the wake-up latency, the compute
/// time per tick (events only) and the measured period (wake to wake). Percentile(p) is the
/// upper edge of the bin holding the p-quantile, capped at the max, so p50 ≤ p99 ≤ max. Read
/// them from the monitor or after Run returns (not from another thread during Run).
///
/// Refuses (std::invalid_argument, at construction): a system with continuous state (naming
/// every leaf that has it: it cannot be integrated in real time — replace the plant by the
/// hardware block), witness functions (the same reason), an event period or offset that is not
/// a whole number of ticks, a context time that is not on the tick grid (the events would run
/// up to a tick late, stamped with the tick's time), and a bad config. An input port without a
/// value throws std::logic_error from Initialize (as the Simulator does).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dac/systems/framework/context.h"
#include "dac/systems/framework/event_engine.h"
#include "dac/systems/framework/system.h"

namespace dac::hardware {

/// What to do about the real-time settings (after libfranka's RealtimeConfig).
enum class RealtimeConfig { kEnforce, kBestEffort, kIgnore };
enum class TickSource { kClock, kExternal };

struct RealtimeExecutorConfig {
  TickSource tick_source = TickSource::kClock;
  std::chrono::nanoseconds period{1'000'000};  ///< 1 ms, the paper's 1 kHz
  RealtimeConfig realtime = RealtimeConfig::kBestEffort;
  int priority = 80;        ///< SCHED_FIFO priority, 1…99
  int cpu = -1;             ///< pin the executing thread to this CPU; −1 = leave the affinity
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 64 * 1024;
  int histogram_bins = 10'000;                         ///< per histogram
  std::chrono::nanoseconds histogram_bin_width{1000};  ///< 1 µs bins: 0…10 ms
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// A fixed-bin histogram of non-negative durations in nanoseconds (negative values count as 0).
class DurationHistogram {
 public:
  DurationHistogram(int bins, std::int64_t bin_width_ns);
  void Add(std::int64_t ns) {
    if (ns < 0) ns = 0;
    const std::int64_t bin = ns / bin_width_;
    if (bin < static_cast<std::int64_t>(counts_.size())) {
      ++counts_[static_cast<size_t>(bin)];
    } else {
      ++overflow_;
    }
    ++total_;
    sum_ += static_cast<double>(ns);
    if (ns > max_) max_ = ns;
    if (ns < min_ || total_ == 1) min_ = ns;
  }
  void Reset();

  std::uint64_t total() const { return total_; }
  std::uint64_t overflow() const { return overflow_; }
  std::int64_t bin_width_ns() const { return bin_width_; }
  const std::vector<std::uint64_t>& counts() const { return counts_; }
  std::int64_t min_ns() const { return total_ == 0 ? 0 : min_; }
  std::int64_t max_ns() const { return max_; }
  double mean_ns() const { return total_ == 0 ? 0.0 : sum_ / static_cast<double>(total_); }
  /// The upper edge of the bin that holds the p-quantile (p in [0, 1]), capped at max_ns();
  /// max_ns() if it lies in the overflow; 0 when empty.
  std::int64_t Percentile(double p) const;

 private:
  std::vector<std::uint64_t> counts_;
  std::int64_t bin_width_;
  std::uint64_t overflow_ = 0;
  std::uint64_t total_ = 0;
  double sum_ = 0;
  std::int64_t min_ = 0;
  std::int64_t max_ = 0;
};

struct RealtimeStatistics {
  RealtimeStatistics(int bins, std::int64_t bin_width_ns)
      : wake_latency(bins, bin_width_ns),
        compute_time(bins, bin_width_ns),
        period(bins, bin_width_ns) {}
  std::int64_t ticks = 0;              ///< ticks run
  std::int64_t overruns = 0;           ///< ticks that ended after the next deadline
  std::int64_t skipped_deadlines = 0;  ///< deadlines dropped after overruns
  DurationHistogram wake_latency;      ///< kClock: wake − deadline; kExternal: period jitter
  DurationHistogram compute_time;      ///< events of one tick (not the monitor)
  DurationHistogram period;            ///< wake to wake, from the second tick of a Run
};

/// What the executor got of the real-time settings in the last Run.
struct RealtimeSetupStatus {
  bool attempted = false;  ///< false under RealtimeConfig::kIgnore
  bool memory_locked = false;
  bool fifo = false;     ///< SCHED_FIFO at the configured priority
  bool pinned = false;   ///< pinned to config.cpu (true when cpu < 0: nothing asked)
  std::string failures;  ///< "" or what failed, e.g. "sched_setscheduler(SCHED_FIFO, 80): EPERM"
  bool ok() const { return failures.empty(); }
};

/// Passed to the monitor after every tick.
struct TickInfo {
  std::int64_t tick = 0;             ///< k (counts skipped deadlines)
  double time = 0;                   ///< t_k
  std::int64_t wake_latency_ns = 0;  ///< as in the histogram
  std::int64_t compute_ns = 0;
  bool overrun = false;  ///< the events alone ended after the next deadline
};

enum class TickAction { kContinue, kStop };
enum class ExecutorStatus { kReachedDuration, kStopRequested, kMonitorStopped };

class RealtimeExecutorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
class RealtimeSetupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RealtimeExecutor {
 public:
  /// `system` must outlive the executor. With no context, a default one.
  explicit RealtimeExecutor(const systems::System& system,
                            std::unique_ptr<systems::Context> context = nullptr,
                            RealtimeExecutorConfig config = {});
  ~RealtimeExecutor();
  RealtimeExecutor(const RealtimeExecutor&) = delete;
  RealtimeExecutor& operator=(const RealtimeExecutor&) = delete;

  /// Checks the inputs, opens the blocks' resources (System::OpenResources: FriRobot binds its
  /// socket here; a failure throws ResourceError naming the block, before any tick), runs the
  /// initialization events and the per-step publishes. Called by the first Run if not before.
  /// May allocate.
  void Initialize();
  /// Runs ticks for `duration` seconds of deadlines (+∞: until stopped). See the header comment.
  ExecutorStatus Run(double duration);
  /// Thread-safe, non-blocking.
  void Stop() { stop_requested_.store(true, std::memory_order_release); }

  /// Called after every tick on the executing thread; kStop ends Run. Must not allocate if the
  /// tick is to stay allocation-free (std::function's call itself does not).
  void set_monitor(std::function<TickAction(const TickInfo&, const systems::Context&)> monitor);

  const RealtimeStatistics& statistics() const { return stats_; }
  void ResetStatistics();
  const RealtimeSetupStatus& setup_status() const { return setup_; }
  const RealtimeExecutorConfig& config() const { return config_; }
  const systems::System& get_system() const { return system_; }
  const systems::Context& get_context() const { return *context_; }
  systems::Context& get_mutable_context() { return *context_; }
  const systems::EventEngine& engine() const { return *engine_; }
  /// The next tick's k.
  std::int64_t next_tick() const { return next_tick_; }
  bool is_initialized() const { return initialized_; }

 private:
  class RealtimeGuard;
  void RunTick(std::int64_t k);
  // Throws (kEnforce) or warns once (kBestEffort) when the real-time setup failed.
  void CheckRealtimeSetup();
  // Runs tick k woken at `wake`, `latency` late, and measures it; then the monitor (an overrun
  // when `overrun_after` and it finished past `next_deadline`). Sets when the tick finished;
  // true when the monitor asked to stop.
  bool RunMeasuredTick(std::int64_t k, std::int64_t wake, std::int64_t latency, bool overrun_after,
                       std::int64_t next_deadline, std::int64_t& finished);
  [[noreturn]] void ThrowTickError(std::int64_t k, bool in_monitor);

  const systems::System& system_;
  std::unique_ptr<systems::Context> context_;
  RealtimeExecutorConfig config_;
  std::unique_ptr<systems::EventEngine> engine_;
  std::function<TickAction(const TickInfo&, const systems::Context&)> monitor_;
  RealtimeStatistics stats_;
  RealtimeSetupStatus setup_;
  std::atomic<bool> stop_requested_{false};
  bool warned_ = false;
  bool initialized_ = false;
  bool ticked_since_initialize_ = false;
  double t0_ = 0;
  std::int64_t next_tick_ = 0;
};

}  // namespace dac::hardware
