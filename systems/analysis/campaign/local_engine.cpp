// MakeLocalEngine (engine.h): a pool of threads taking indices from one shared queue.
#include <algorithm>
#include <atomic>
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

  void Run(const std::vector<std::size_t>& pending, const RunFunction& run,
           const ResultSink& sink) override {
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex sink_mutex;
    std::exception_ptr sink_error;
    auto work = [&] {
      while (!stop.load()) {
        const std::size_t k = next.fetch_add(1);
        if (k >= pending.size()) return;
        RunResult result;
        try {
          result = run(pending[k]);
        } catch (const std::exception& e) {  // the contract says never; report it anyway
          result = RunResult::Failed(pending[k], e.what());
        } catch (...) {
          result = RunResult::Failed(pending[k], "unknown exception");
        }
        const std::lock_guard<std::mutex> lock(sink_mutex);
        if (stop.load()) return;
        try {
          sink(result);
        } catch (...) {
          sink_error = std::current_exception();
          stop.store(true);
          return;
        }
      }
    };
    const int n =
        static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(workers_), pending.size()));
    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(n));
    for (int i = 1; i < n; ++i) threads.emplace_back(work);
    if (n > 0) work();  // the calling thread is a worker too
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
