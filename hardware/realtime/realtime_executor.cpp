#include "dac/hardware/realtime/realtime_executor.h"

#include <alloca.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>

namespace dac::hardware {

namespace {

std::int64_t Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::string ErrnoText(int error) {
  const char* name = strerrorname_np(error);
  return std::string(name != nullptr ? name : "errno " + std::to_string(error)) + " (" +
         std::strerror(error) + ")";
}

std::string FormatSeconds(double t) {
  std::ostringstream os;
  os.precision(9);
  os << t;
  return os.str();
}

bool IsWholeMultiple(double value, double unit) {
  const double ratio = value / unit;
  return std::abs(ratio - std::round(ratio)) <= 1e-6 * std::max(1.0, std::abs(ratio));
}

void PrefaultStack(std::size_t bytes) {
  if (bytes == 0) return;
  auto* stack = static_cast<volatile char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) stack[i] = 0;
  stack[bytes - 1] = 0;
}

RealtimeExecutorConfig Validated(const RealtimeExecutorConfig& config) {
  config.Validate();
  return config;
}

}  // namespace

// ---- config and histogram
// ------------------------------------------------------------------------

void RealtimeExecutorConfig::Validate() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("RealtimeExecutorConfig: " + what);
  };
  if (period.count() <= 0)
    fail("period must be > 0 (was " + std::to_string(period.count()) + " ns)");
  if (priority < 1 || priority > 99)
    fail("priority must be a SCHED_FIFO priority in 1..99 (was " + std::to_string(priority) + ")");
  if (cpu < -1 || cpu >= CPU_SETSIZE)
    fail("cpu must be -1 (no pinning) or a CPU index in 0.." + std::to_string(CPU_SETSIZE - 1) +
         " (was " + std::to_string(cpu) + ")");
  if (histogram_bins < 1)
    fail("histogram_bins must be >= 1 (was " + std::to_string(histogram_bins) + ")");
  if (histogram_bin_width.count() <= 0)
    fail("histogram_bin_width must be > 0 (was " + std::to_string(histogram_bin_width.count()) +
         " ns)");
}

DurationHistogram::DurationHistogram(int bins, std::int64_t bin_width_ns)
    : counts_(static_cast<size_t>(std::max(bins, 1)), 0),
      bin_width_(std::max<std::int64_t>(bin_width_ns, 1)) {}

void DurationHistogram::Reset() {
  std::fill(counts_.begin(), counts_.end(), 0);
  overflow_ = total_ = 0;
  sum_ = 0;
  min_ = max_ = 0;
}

std::int64_t DurationHistogram::Percentile(double p) const {
  if (total_ == 0) return 0;
  p = std::clamp(p, 0.0, 1.0);
  const auto target = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(total_))));
  std::uint64_t cumulative = 0;
  for (size_t b = 0; b < counts_.size(); ++b) {
    cumulative += counts_[b];
    if (cumulative >= target) return std::min(static_cast<std::int64_t>(b + 1) * bin_width_, max_);
  }
  return max_;
}

// ---- real-time settings
// ---------------------------------------------------------------------------

/// Applies the real-time settings to the calling thread for one Run and restores the scheduling
/// policy and affinity when destroyed (the memory lock stays).
class RealtimeExecutor::RealtimeGuard {
 public:
  RealtimeGuard(const RealtimeExecutorConfig& config, RealtimeSetupStatus* status)
      : thread_(pthread_self()) {
    *status = RealtimeSetupStatus{};
    status->pinned = config.cpu < 0;
    if (config.realtime == RealtimeConfig::kIgnore) return;
    status->attempted = true;
    std::string failures;
    auto add = [&failures](const std::string& what) {
      if (!failures.empty()) failures += "; ";
      failures += what;
    };
    if (config.lock_memory) {
#if defined(__SANITIZE_ADDRESS__)
      add("mlockall skipped: built with AddressSanitizer");
#else
      if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        status->memory_locked = true;
      } else {
        add("mlockall(MCL_CURRENT | MCL_FUTURE): " + ErrnoText(errno));
      }
#endif
    }
    if (pthread_getschedparam(thread_, &old_policy_, &old_param_) == 0) have_old_sched_ = true;
    sched_param param{};
    param.sched_priority = config.priority;
    if (const int rc = pthread_setschedparam(thread_, SCHED_FIFO, &param); rc == 0) {
      status->fifo = true;
      changed_sched_ = true;
    } else {
      add("pthread_setschedparam(SCHED_FIFO, " + std::to_string(config.priority) +
          "): " + ErrnoText(rc));
    }
    if (config.cpu >= 0) {
      if (pthread_getaffinity_np(thread_, sizeof(old_mask_), &old_mask_) == 0)
        have_old_mask_ = true;
      cpu_set_t mask;
      CPU_ZERO(&mask);
      CPU_SET(config.cpu, &mask);
      if (const int rc = pthread_setaffinity_np(thread_, sizeof(mask), &mask); rc == 0) {
        status->pinned = true;
        changed_mask_ = true;
      } else {
        add("pthread_setaffinity_np(cpu " + std::to_string(config.cpu) + "): " + ErrnoText(rc));
      }
    }
    PrefaultStack(config.prefault_stack_bytes);
    status->failures = std::move(failures);
  }

  ~RealtimeGuard() {
    if (changed_sched_ && have_old_sched_) pthread_setschedparam(thread_, old_policy_, &old_param_);
    if (changed_mask_ && have_old_mask_)
      pthread_setaffinity_np(thread_, sizeof(old_mask_), &old_mask_);
  }

  RealtimeGuard(const RealtimeGuard&) = delete;
  RealtimeGuard& operator=(const RealtimeGuard&) = delete;

 private:
  pthread_t thread_;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
  cpu_set_t old_mask_{};
  bool have_old_sched_ = false, changed_sched_ = false;
  bool have_old_mask_ = false, changed_mask_ = false;
};

// ---- the executor
// ---------------------------------------------------------------------------------

RealtimeExecutor::RealtimeExecutor(const systems::System& system,
                                   std::unique_ptr<systems::Context> context,
                                   RealtimeExecutorConfig config)
    : system_(system),
      context_(context ? std::move(context) : system.CreateDefaultContext()),
      config_(Validated(config)),
      stats_(config_.histogram_bins, config_.histogram_bin_width.count()) {
  if (&context_->system() != &system_ || !context_->is_root()) {
    throw std::invalid_argument("RealtimeExecutor: the context given is of '" +
                                context_->system().get_name() + "', not a root context of '" +
                                system_.get_name() + "'");
  }
  engine_ = std::make_unique<systems::EventEngine>(system_, context_.get());

  const auto continuous = engine_->LeavesWithContinuousState();
  if (!continuous.empty()) {
    std::string names;
    for (const systems::System* leaf : continuous) {
      if (!names.empty()) names += ", ";
      names += "'" + leaf->get_name() + "' (" + std::to_string(leaf->num_continuous_states()) +
               " continuous state" + (leaf->num_continuous_states() == 1 ? "" : "s") + ")";
    }
    throw std::invalid_argument(
        "RealtimeExecutor: '" + system_.get_name() + "' has continuous state in " + names +
        ", which cannot be integrated in real time: run a discrete diagram (replace the simulated "
        "plant by the hardware block, e.g. FriRobot) or simulate it with the Simulator");
  }
  const auto witnesses = engine_->LeavesWithWitnesses();
  if (!witnesses.empty()) {
    std::string names;
    for (const systems::System* leaf : witnesses) {
      if (!names.empty()) names += ", ";
      names += "'" + leaf->get_name() + "'";
    }
    throw std::invalid_argument("RealtimeExecutor: '" + system_.get_name() +
                                "' declares witness functions in " + names +
                                ", which need an integrator: use the Simulator");
  }
  const double tick = static_cast<double>(config_.period.count()) * 1e-9;
  for (const auto& pe : engine_->periodic_events()) {
    const double period = pe.event->period;
    const double offset = pe.event->offset;
    if (!IsWholeMultiple(period, tick) || std::round(period / tick) < 1 ||
        !IsWholeMultiple(offset, tick)) {
      throw std::invalid_argument(
          "RealtimeExecutor: a periodic " + std::string(systems::ToString(pe.event->action())) +
          " of '" + engine_->leaf(pe.leaf).get_name() + "' has period " + FormatSeconds(period) +
          " s and offset " + FormatSeconds(offset) +
          " s, not whole numbers of the executor's tick of " + FormatSeconds(tick) + " s");
    }
  }
  t0_ = context_->get_time();
  if (!std::isfinite(t0_) || !IsWholeMultiple(t0_, tick)) {
    throw std::invalid_argument("RealtimeExecutor: the context's time " + FormatSeconds(t0_) +
                                " s is not on the tick grid (a whole number of ticks of " +
                                FormatSeconds(tick) +
                                " s): the events would run up to a tick late; start at a "
                                "multiple of the tick");
  }
}

RealtimeExecutor::~RealtimeExecutor() = default;

void RealtimeExecutor::set_monitor(
    std::function<TickAction(const TickInfo&, const systems::Context&)> monitor) {
  monitor_ = std::move(monitor);
}

void RealtimeExecutor::ResetStatistics() {
  stats_.ticks = stats_.overruns = stats_.skipped_deadlines = 0;
  stats_.wake_latency.Reset();
  stats_.compute_time.Reset();
  stats_.period.Reset();
}

void RealtimeExecutor::Initialize() {
  try {
    system_.ThrowIfAnyInputMissing(*context_);
  } catch (const std::logic_error& e) {
    throw std::logic_error(std::string("RealtimeExecutor::Initialize: ") + e.what());
  }
  context_->SetTime(t0_);
  engine_->ResetPeriodicSchedule();
  system_.OpenResources(context_.get());
  try {
    engine_->RunInitializationEvents();
    engine_->RunPerStepPublishes();
  } catch (...) {
    const std::string what = systems::CurrentExceptionMessage();
    std::throw_with_nested(RealtimeExecutorError(
        "RealtimeExecutor: initialization: " + engine_->DescribeActiveEvent() + " threw: " + what));
  }
  next_tick_ = 0;
  ticked_since_initialize_ = false;
  initialized_ = true;
}

void RealtimeExecutor::ThrowTickError(std::int64_t k, bool in_monitor) {
  // Called from a catch block: the current exception is the one a tick threw.
  const std::string what = systems::CurrentExceptionMessage();
  const std::string event = in_monitor ? "" : engine_->DescribeActiveEvent();
  const std::string where = !event.empty() ? event : "the monitor of '" + system_.get_name() + "'";
  std::throw_with_nested(RealtimeExecutorError("RealtimeExecutor: tick " + std::to_string(k) +
                                               " at t = " + FormatSeconds(context_->get_time()) +
                                               " s: " + where + " threw: " + what));
}

void RealtimeExecutor::RunTick(std::int64_t k) {
  // The tick's time: the due events' own (offset + j·period, as the Simulator runs them), which
  // t₀ + k·tick is up to rounding.
  context_->SetTime(engine_->EventTime(
      t0_ + static_cast<double>(k) * (static_cast<double>(config_.period.count()) * 1e-9)));
  try {
    // The per-step publishes close the previous tick (as the Simulator's close a step); the
    // first tick's were run by Initialize.
    if (ticked_since_initialize_) engine_->RunPerStepPublishes();
    ticked_since_initialize_ = true;
    engine_->RunPeriodicEventsDue();
    engine_->RunPerStepUpdates();
  } catch (...) {
    next_tick_ = k + 1;
    ThrowTickError(k, false);
  }
}

namespace {

// The deadlines of a Run of `duration` s at `period` ns (+inf, or one too long: practically
// forever).
std::int64_t DeadlinesIn(double duration, std::int64_t period) {
  constexpr std::int64_t kForever = std::numeric_limits<std::int64_t>::max() / 4;
  const double wanted = std::round(duration * 1e9 / static_cast<double>(period));
  return wanted >= static_cast<double>(kForever) ? kForever : static_cast<std::int64_t>(wanted);
}

// A Run's grid: deadline k is base + (k - first) * period; it ends before tick `end`.
struct TickGrid {
  std::int64_t first, end, base, period;
  std::int64_t Deadline(std::int64_t k) const { return base + (k - first) * period; }
};

// When a tick woke, and how late (ns): against its deadline on the clock; as fast as possible,
// against the period after the previous wake.
struct Wake {
  std::int64_t time = 0;
  std::int64_t latency = 0;
};

Wake WakeOnClock(std::int64_t deadline) {
  SleepUntil(deadline);
  const std::int64_t wake = Now();
  return {wake, wake - deadline};
}

Wake WakeFreeRunning(std::int64_t previous_wake, std::int64_t previous_finish,
                     std::int64_t period) {
  // Nothing happens between the end of the last tick and this one: reuse that clock reading.
  const std::int64_t wake = previous_finish >= 0 ? previous_finish : Now();
  return {wake, previous_wake >= 0 ? std::abs(wake - previous_wake - period) : 0};
}

// After tick k overran (finished past the next deadline): the first deadline still ahead, not
// past the end of this Run; the overrun and the deadlines skipped counted.
std::int64_t TickAfterOverrun(const TickGrid& grid, std::int64_t k, std::int64_t finished,
                              RealtimeStatistics& stats) {
  ++stats.overruns;
  const std::int64_t next =
      std::min(grid.first + (finished - grid.base) / grid.period + 1, grid.end);
  stats.skipped_deadlines += next - (k + 1);
  return next;
}

}  // namespace

void RealtimeExecutor::CheckRealtimeSetup() {
  if (!setup_.attempted || setup_.ok()) return;
  if (config_.realtime == RealtimeConfig::kEnforce) {
    throw RealtimeSetupError(
        "RealtimeExecutor: real time required (RealtimeConfig::kEnforce) "
        "for '" +
        system_.get_name() + "' but " + setup_.failures);
  }
  if (!warned_) {
    warned_ = true;
    std::fprintf(stderr,
                 "RealtimeExecutor: WARNING: not real time for '%s' (RealtimeConfig::kBestEffort,"
                 " continuing without): %s. Run as root or grant CAP_SYS_NICE and CAP_IPC_LOCK "
                 "(ulimit -r / -l).\n",
                 system_.get_name().c_str(), setup_.failures.c_str());
  }
}

bool RealtimeExecutor::RunMeasuredTick(std::int64_t k, std::int64_t wake, std::int64_t latency,
                                       bool overrun_after, std::int64_t next_deadline,
                                       std::int64_t& finished) {
  RunTick(k);
  const std::int64_t done = Now();
  const std::int64_t compute = done - wake;
  ++stats_.ticks;
  stats_.wake_latency.Add(latency);
  stats_.compute_time.Add(compute);
  next_tick_ = k + 1;
  finished = done;
  if (!monitor_) return false;
  TickInfo info;
  info.tick = k;
  info.time = context_->get_time();
  info.wake_latency_ns = latency;
  info.compute_ns = compute;
  info.overrun = overrun_after && done > next_deadline;
  bool stop = false;
  try {
    stop = monitor_(info, *context_) == TickAction::kStop;
  } catch (...) {
    ThrowTickError(k, true);
  }
  finished = Now();
  return stop;
}

ExecutorStatus RealtimeExecutor::Run(double duration) {
  if (std::isnan(duration) || duration < 0) {
    throw std::invalid_argument("RealtimeExecutor::Run(" + FormatSeconds(duration) +
                                "): the duration must be >= 0 (or +inf: until stopped)");
  }
  if (!initialized_) Initialize();
  const std::int64_t period = config_.period.count();
  const std::int64_t deadlines = DeadlinesIn(duration, period);
  const bool clock = config_.tick_source == TickSource::kClock;

  RealtimeGuard guard(config_, &setup_);
  CheckRealtimeSetup();

  const std::int64_t first = next_tick_;
  const TickGrid grid{first, first + deadlines, Now() + period, period};  // base: tick `first`'s
  std::int64_t previous_wake = -1;
  std::int64_t previous_finish = -1;
  std::int64_t k = first;
  ExecutorStatus status = ExecutorStatus::kReachedDuration;
  while (k < grid.end) {
    if (stop_requested_.load(std::memory_order_acquire)) {
      status = ExecutorStatus::kStopRequested;
      break;
    }
    const std::int64_t deadline = grid.Deadline(k);
    const Wake wake =
        clock ? WakeOnClock(deadline) : WakeFreeRunning(previous_wake, previous_finish, period);
    if (clock && stop_requested_.load(std::memory_order_acquire)) {
      status = ExecutorStatus::kStopRequested;
      break;
    }
    if (previous_wake >= 0) stats_.period.Add(wake.time - previous_wake);
    previous_wake = wake.time;

    std::int64_t finished = 0;
    const bool monitor_stop =
        RunMeasuredTick(k, wake.time, wake.latency, clock, deadline + period, finished);
    k = clock && finished > deadline + period ? TickAfterOverrun(grid, k, finished, stats_) : k + 1;
    next_tick_ = k;
    previous_finish = finished;
    if (monitor_stop) {
      status = ExecutorStatus::kMonitorStopped;
      break;
    }
  }
  stop_requested_.store(false, std::memory_order_release);
  return status;
}

}  // namespace dac::hardware
