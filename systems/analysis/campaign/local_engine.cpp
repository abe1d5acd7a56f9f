// MakeLocalEngine (engine.h): a pool of threads taking indices from one shared queue; the calling
// thread hands their results to the sink.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {

namespace {

class LocalEngine final : public Engine {
 public:
  explicit LocalEngine(int workers) : workers_(workers) {}

  // The workers never wait for the sink (a campaign's writes and fsyncs the journal): each puts
  // its result in `done` and starts its next run at once, while the calling thread, which runs
  // no run, calls the sink. A worker waits only when `n` results are already waiting for a sink
  // slower than the runs, so that a sink that throws stops the pool after at most one run per
  // worker in flight and one waiting.
  void Run(const std::vector<std::size_t>& pending, const RunFunction& run,
           const ResultSink& sink) override {
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(workers_), pending.size());
    if (n == 0) return;
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    std::condition_variable changed;  // a result added or taken, a worker done, the stop
    std::deque<RunResult> done;       // guarded by mutex
    std::size_t running = n;          // workers not yet returned; guarded by mutex
    bool stop = false;                // the sink threw; guarded by mutex
    auto work = [&] {
      for (;;) {
        {
          std::unique_lock lock(mutex);
          changed.wait(lock, [&] { return stop || done.size() < n; });
          if (stop) break;
        }
        const std::size_t k = next.fetch_add(1);
        if (k >= pending.size()) break;
        RunResult result;
        try {
          result = run(pending[k]);
        } catch (const std::exception& e) {  // the contract says never; report it anyway
          result = RunResult::Failed(pending[k], e.what());
        } catch (...) {
          result = RunResult::Failed(pending[k], "unknown exception");
        }
        {
          const std::lock_guard lock(mutex);
          done.push_back(std::move(result));
        }
        changed.notify_all();
      }
      {
        const std::lock_guard lock(mutex);
        --running;
      }
      changed.notify_all();
    };
    std::vector<std::thread> threads;
    threads.reserve(n);
    for (std::size_t i = 0; i < n; ++i) threads.emplace_back(work);

    std::exception_ptr sink_error;
    std::unique_lock lock(mutex);
    for (;;) {
      changed.wait(lock, [&] { return !done.empty() || running == 0; });
      if (done.empty()) break;  // every worker returned and every result was handed over
      RunResult result = std::move(done.front());
      done.pop_front();
      if (stop) continue;  // after the sink's exception: the rest is dropped
      lock.unlock();
      changed.notify_all();  // a slot for a waiting worker
      try {
        sink(result);
      } catch (...) {
        sink_error = std::current_exception();
        lock.lock();
        stop = true;
        changed.notify_all();
        continue;
      }
      lock.lock();
    }
    lock.unlock();
    for (auto& t : threads) t.join();
    if (sink_error) std::rethrow_exception(sink_error);
  }

  int workers() const override { return workers_; }

 private:
  int workers_;
};

}  // namespace

std::unique_ptr<Engine> MakeLocalEngine(int workers) {
  if (workers < 0) {
    throw std::invalid_argument("MakeLocalEngine: workers must be >= 0 (0: one per core), got " +
                                std::to_string(workers));
  }
  if (workers == 0) workers = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return std::make_unique<LocalEngine>(workers);
}

}  // namespace dac::campaign
