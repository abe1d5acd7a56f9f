#pragma once
/// Engine — how a campaign's runs are executed: given the indices still to run and a thread-safe
/// function that performs one run, an engine runs each index once, in any order, and hands every
/// result to a sink (on one thread at a time). MakeLocalEngine: a thread pool with a dynamic work
/// queue (runs differ in cost), the sink on the calling thread; the MPI engine (mpi_engine.h)
/// spreads the same work over the ranks of an MPI job.
///
/// RunResult travels between processes as one line of JSON (Encode / Decode), which is also the
/// campaign journal's line format: {"index": i, "ok": b, "error": "...", "values": [...],
/// "wall_time_s": w}, doubles written in shortest round-trip form (Decode(Encode(r)) == r
/// exactly), NaN and ±infinity as the strings "nan", "inf", "-inf".

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace dac::campaign {

/// One finished run: its index in the design and one results row (the metrics, or the error).
struct RunResult {
  std::size_t index = 0;
  bool ok = true;
  std::string error;
  std::vector<double> values;
  double wall_time_s = 0;

  /// A finished run with its metrics.
  static RunResult Ok(std::size_t index, std::vector<double> values = {});
  /// A failed run: its error text, and `num_values` NaN metrics.
  static RunResult Failed(std::size_t index, std::string error, std::size_t num_values = 0);

  /// One line of JSON (no newline inside).
  std::string Encode() const;
  /// The inverse of Encode; throws std::invalid_argument naming what is missing or malformed.
  static RunResult Decode(std::string_view text);
  /// Field-wise identity, NaN equal to NaN (for round-trip checks).
  bool SameAs(const RunResult& other) const;
};

using RunFunction = std::function<RunResult(std::size_t index)>;  // thread-safe; never throws
                                                                  // (catches and returns ok=false)
using ResultSink = std::function<void(const RunResult&)>;  // called on one thread at a time (the
                                                           // engine serialises)

class Engine {
 public:
  virtual ~Engine() = default;
  /// Runs every index of `pending` once (any order), calling `sink` for each result as it
  /// finishes. On MPI ranks other than 0 `sink` is never called and Run returns when the work is
  /// done.
  virtual void Run(const std::vector<std::size_t>& pending, const RunFunction& run,
                   const ResultSink& sink) = 0;
  /// Calls `step` on the root process only and tells every process how it went: if it threw
  /// there, it throws on every process (the root rethrows its exception, the others throw
  /// std::runtime_error with its message). Every process calls it, before Run: the campaign
  /// takes its folder (the lock, the journal) here, so that no process writes before the root
  /// owns the folder and every process stops, each with the root's error, if it cannot.
  virtual void OnRoot(const std::function<void()>& step) { step(); }
  virtual int workers() const = 0;
  virtual bool is_root() const { return true; }  // the process that writes the outputs
};

/// Threads; 0 = one per core (std::thread::hardware_concurrency). The workers never wait for the
/// sink: the calling thread calls it while they go on with their next runs (a worker pauses only
/// while `workers` results already wait for a sink slower than the runs). A run function that
/// throws anyway is reported as a failed result with the exception's text; an exception from the
/// sink stops the pool (no new runs start) and is rethrown by Run once the workers have finished.
/// Throws std::invalid_argument for workers < 0.
std::unique_ptr<Engine> MakeLocalEngine(int workers);

}  // namespace dac::campaign
