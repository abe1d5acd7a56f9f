#include "dac/systems/analysis/campaign/mpi_engine.h"

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#if DAC_HAVE_MPI
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

// The C API only (OpenMPI's and MPICH's deprecated C++ bindings are not needed).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace dac::campaign {

namespace {

bool EnvSet(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0';
}

long EnvLong(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? 0 : std::strtol(v, nullptr, 10);
}

// How many processes the launcher says it started (0: it does not say).
[[maybe_unused]] long LaunchedProcesses() {
  if (EnvSet("OMPI_COMM_WORLD_SIZE")) return EnvLong("OMPI_COMM_WORLD_SIZE");
  if (EnvSet("PMI_SIZE")) return EnvLong("PMI_SIZE");
  return EnvLong("SLURM_STEP_NUM_TASKS");  // srun's tasks (not set in a batch script itself)
}

}  // namespace

bool LaunchedUnderMpi() {
  if (EnvSet("OMPI_COMM_WORLD_SIZE")) return true;               // OpenMPI's mpirun
  if (EnvSet("PMI_SIZE") || EnvSet("PMI_RANK")) return true;     // MPICH hydra, Slurm PMI2
  if (EnvSet("PMIX_RANK")) return true;                          // PMIx (srun --mpi=pmix)
  return EnvSet("SLURM_PROCID") && EnvLong("SLURM_NTASKS") > 1;  // srun
}

#if !DAC_HAVE_MPI

bool MpiAvailable() { return false; }

std::unique_ptr<Engine> MakeMpiEngine(int) {
  throw std::runtime_error(
      "this dac_campaign was built without MPI (CMake found no MPI: install openmpi-bin and "
      "libopenmpi-dev and re-configure); run it without mpirun/srun");
}

#else

bool MpiAvailable() { return true; }

// OpenMPI's handles (MPI_COMM_WORLD, MPI_CHAR, ...) are macros with C casts.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"

namespace {

using Clock = std::chrono::steady_clock;

// Worker → rank 0: a request for work; empty, or an encoded RunResult (the run it finished).
constexpr int kTagRequest = 1;
// Rank 0 → worker: one run index (uint64), or stop (no payload).
constexpr int kTagWork = 2;
constexpr int kTagStop = 3;

// Each worker thread of a rank ≥ 1 holds this many request tokens: one for the run it computes
// and one for the run queued behind it, so in the steady state a worker starts its next run at
// once instead of waiting for a round trip to rank 0.
constexpr int kTokensPerThread = 2;

// Results the worker threads hand to the main thread (the only one that calls MPI or the sink).
class Outbox {
 public:
  void Push(RunResult r) {
    {
      std::lock_guard lock(mutex_);
      results_.push_back(std::move(r));
    }
    ready_.notify_one();
  }
  std::vector<RunResult> Take() {
    std::lock_guard lock(mutex_);
    std::vector<RunResult> out(std::make_move_iterator(results_.begin()),
                               std::make_move_iterator(results_.end()));
    results_.clear();
    return out;
  }
  // The main thread's pause after one poll. After work (`busy`) none, and the interval starts
  // again at 20 µs; otherwise it waits until a result is pushed or the interval passes, and the
  // interval doubles up to 5 ms. The MPI messages that are not prefetched (start, tail) wait at
  // most one interval.
  void Pause(bool busy) {
    if (busy) {
      wait_ = std::chrono::microseconds(20);
      return;
    }
    std::unique_lock lock(mutex_);
    ready_.wait_for(lock, wait_, [&] { return !results_.empty(); });
    wait_ = std::min<std::chrono::microseconds>(wait_ * 2, std::chrono::microseconds(5000));
  }

 private:
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<RunResult> results_;
  std::chrono::microseconds wait_{20};
};

// Calls `join` when the main thread's loop ends, by return or by exception: the worker threads
// finish their runs before the engine returns or rethrows.
class JoinOnExit {
 public:
  explicit JoinOnExit(std::function<void()> join) : join_(std::move(join)) {}
  JoinOnExit(const JoinOnExit&) = delete;
  JoinOnExit& operator=(const JoinOnExit&) = delete;
  ~JoinOnExit() { join_(); }

 private:
  std::function<void()> join_;
};

// One run, never throwing: an exception becomes a failed result naming the rank.
RunResult RunOne(const RunFunction& run, std::size_t index, int rank) {
  const auto start = Clock::now();
  try {
    RunResult r = run(index);
    r.index = index;
    return r;
  } catch (const std::exception& e) {
    RunResult r;
    r.index = index;
    r.ok = false;
    r.error = "rank " + std::to_string(rank) + ": " + e.what();
    r.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  } catch (...) {
    RunResult r;
    r.index = index;
    r.ok = false;
    r.error = "rank " + std::to_string(rank) + ": unknown exception";
    r.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }
}

class MpiEngine final : public Engine {
 public:
  explicit MpiEngine(int threads_per_rank) : threads_(threads_per_rank) {
    if (threads_per_rank < 1) {
      throw std::invalid_argument("MpiEngine: threads_per_rank must be >= 1, got " +
                                  std::to_string(threads_per_rank));
    }
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = MPI_THREAD_SINGLE;
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        throw std::runtime_error("MPI_Init_thread failed");
      }
      owns_mpi_ = true;
      if (provided < MPI_THREAD_FUNNELED) {
        throw std::runtime_error(
            "the MPI library provides thread level " + std::to_string(provided) +
            " (MPI_THREAD_SINGLE); the campaign needs MPI_THREAD_FUNNELED: worker threads "
            "simulate while the main thread alone calls MPI");
      }
    }
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // A launcher that MPI cannot talk to (e.g. srun without the PMI plugin this MPI uses) starts
    // N singletons, each of which would run the whole campaign into the same files.
    if (const long launched = LaunchedProcesses(); size_ == 1 && launched > 1) {
      throw std::runtime_error(
          Where() + ": launched as one of " + std::to_string(launched) +
          " processes, but MPI sees a job of 1: this MPI cannot reach the launcher (under Slurm "
          "try srun --mpi=pmix, or mpirun)");
    }
    Check(MPI_Comm_dup(MPI_COMM_WORLD, &comm_), "MPI_Comm_dup");
    MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN);
    slots_.assign(static_cast<std::size_t>(size_), 0);
    Check(MPI_Allgather(&threads_, 1, MPI_INT, slots_.data(), 1, MPI_INT, comm_),
          "MPI_Allgather of the worker counts");
    for (int s : slots_) total_workers_ += s;
    thread_ = std::this_thread::get_id();
  }

  ~MpiEngine() override {
    // Destroyed by an exception that not every rank has (the launcher ends the others): no
    // MPI_Finalize, which would wait for them. One that OnRoot gave every rank: finalise.
    if (std::uncaught_exceptions() > 0 && size_ > 1 && !stopped_together_) return;
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (owns_mpi_ && !finalized) MPI_Finalize();
  }

  void Run(const std::vector<std::size_t>& pending, const RunFunction& run,
           const ResultSink& sink) override {
    if (std::this_thread::get_id() != thread_) {
      throw std::logic_error(Where() + ": Run must be called from the thread that made the engine");
    }
    if (rank_ == 0) {
      RunRoot(pending, run, sink);
    } else {
      RunWorker(run);
    }
  }

  void OnRoot(const std::function<void()>& step) override {
    if (std::this_thread::get_id() != thread_) {
      throw std::logic_error(Where() +
                             ": OnRoot must be called from the thread that made the engine");
    }
    std::exception_ptr failure;
    std::string error;  // rank 0's error; empty: the step succeeded
    if (rank_ == 0) {
      try {
        step();
      } catch (const std::exception& e) {
        failure = std::current_exception();
        error = *e.what() != '\0' ? e.what() : "an exception without a message";
      } catch (...) {
        failure = std::current_exception();
        error = "unknown exception";
      }
    }
    std::uint64_t length = error.size();
    Check(MPI_Bcast(&length, 1, MPI_UINT64_T, 0, comm_), "MPI_Bcast of rank 0's start");
    if (length == 0) return;
    error.resize(static_cast<std::size_t>(length));
    Check(MPI_Bcast(error.data(), static_cast<int>(length), MPI_CHAR, 0, comm_),
          "MPI_Bcast of rank 0's error");
    stopped_together_ = true;  // every rank knows and stops: the destructor may finalise
    if (failure) std::rethrow_exception(failure);
    throw std::runtime_error(Where() + ": rank 0 stopped before any run: " + error);
  }

  int workers() const override { return total_workers_; }
  bool is_root() const override { return rank_ == 0; }

 private:
  std::string Where() const {
    return "MPI rank " + std::to_string(rank_) + " of " + std::to_string(size_);
  }

  void Check(int code, const std::string& call) const {
    if (code == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    throw std::runtime_error(Where() + ": " + call + " failed: " + std::string(text, length));
  }

  // Rank 0: the dispatcher (this thread) and threads_ local workers share the pending list.
  void RunRoot(const std::vector<std::size_t>& pending, const RunFunction& run,
               const ResultSink& sink) {
    std::atomic<std::size_t> next{0};
    std::atomic<bool> quit{false};
    auto take = [&]() -> std::size_t { return next.fetch_add(1); };
    Outbox outbox;
    std::vector<std::thread> local;
    for (int k = 0; k < threads_; ++k) {
      local.emplace_back([&] {
        while (!quit.load()) {
          const std::size_t i = take();
          if (i >= pending.size()) break;
          outbox.Push(RunOne(run, pending[i], 0));
        }
      });
    }
    auto join = [&] {
      quit = true;
      for (auto& t : local) t.join();
    };
    {
      const JoinOnExit joiner(join);
      std::size_t remaining = pending.size();
      // Runs handed to each rank and not reported yet, and the tokens not yet closed by a stop.
      std::vector<int> in_flight(static_cast<std::size_t>(size_), 0);
      int stops_owed = 0;
      for (int r = 1; r < size_; ++r) {
        stops_owed += kTokensPerThread * slots_[static_cast<std::size_t>(r)];
      }
      std::string buffer;
      while (remaining > 0 || stops_owed > 0) {
        bool busy = false;
        for (const RunResult& r : outbox.Take()) {
          sink(r);
          --remaining;
          busy = true;
        }
        int flag = 0;
        MPI_Status status;
        Check(MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, comm_, &flag, &status), "MPI_Iprobe");
        if (flag) {
          busy = true;
          int count = 0;
          Check(MPI_Get_count(&status, MPI_CHAR, &count), "MPI_Get_count");
          buffer.resize(static_cast<std::size_t>(count));
          const int source = status.MPI_SOURCE;
          const auto src = static_cast<std::size_t>(source);
          Check(MPI_Recv(buffer.data(), count, MPI_CHAR, source, kTagRequest, comm_,
                         MPI_STATUS_IGNORE),
                "MPI_Recv of a result from rank " + std::to_string(source));
          if (count > 0) --in_flight[src];
          // The answer first, the journal after: the rank is not kept waiting for the fsync.
          // A request from a rank that already has a run for each of its threads asks for a
          // queued one; near the end it gets a stop instead, so the last runs go to idle
          // threads rather than into a queue.
          const std::size_t handed = std::min(next.load(), pending.size());
          const bool ahead = in_flight[src] >= slots_[src];
          const bool tail = pending.size() - handed < static_cast<std::size_t>(total_workers_);
          const std::size_t i = ahead && tail ? pending.size() : take();
          if (i < pending.size()) {
            const std::uint64_t index = pending[i];
            Check(
                MPI_Send(&index, 1, MPI_UINT64_T, source, kTagWork, comm_),
                "MPI_Send of run " + std::to_string(index) + " to rank " + std::to_string(source));
            ++in_flight[src];
          } else {
            Check(MPI_Send(nullptr, 0, MPI_CHAR, source, kTagStop, comm_),
                  "MPI_Send of stop to rank " + std::to_string(source));
            --stops_owed;
          }
          if (count > 0) {
            sink(RunResult::Decode(buffer));
            --remaining;
          }
        }
        outbox.Pause(busy);
      }
    }
  }

  // Ranks ≥ 1: this thread talks to rank 0, threads_ workers run what it receives.
  void RunWorker(const RunFunction& run) {
    std::mutex mutex;
    std::condition_variable cv;
    std::deque<std::size_t> queue;
    bool quit = false;
    Outbox outbox;
    std::vector<std::thread> local;
    for (int k = 0; k < threads_; ++k) {
      local.emplace_back([&] {
        for (;;) {
          std::size_t index = 0;
          {
            std::unique_lock lock(mutex);
            cv.wait(lock, [&] { return quit || !queue.empty(); });
            if (quit) return;
            index = queue.front();
            queue.pop_front();
          }
          outbox.Push(RunOne(run, index, rank_));
        }
      });
    }
    auto join = [&] {
      {
        std::lock_guard lock(mutex);
        quit = true;
      }
      cv.notify_all();
      for (auto& t : local) t.join();
    };
    {
      const JoinOnExit joiner(join);
      // kTokensPerThread requests per thread: each finished run returns its token with the
      // result; a stop closes one. Done when every token is closed (no run is then left).
      const int tokens = kTokensPerThread * threads_;
      for (int k = 0; k < tokens; ++k) {
        Check(MPI_Send(nullptr, 0, MPI_CHAR, 0, kTagRequest, comm_),
              "MPI_Send of a request to rank 0");
      }
      int stops = 0;
      int running = 0;
      while (stops < tokens || running > 0) {
        bool busy = false;
        for (const RunResult& r : outbox.Take()) {
          const std::string encoded = r.Encode();
          Check(MPI_Send(encoded.data(), static_cast<int>(encoded.size()), MPI_CHAR, 0, kTagRequest,
                         comm_),
                "MPI_Send of the result of run " + std::to_string(r.index) + " to rank 0");
          --running;
          busy = true;
        }
        int flag = 0;
        MPI_Status status;
        Check(MPI_Iprobe(0, MPI_ANY_TAG, comm_, &flag, &status), "MPI_Iprobe");
        if (flag) {
          busy = true;
          if (status.MPI_TAG == kTagWork) {
            std::uint64_t index = 0;
            Check(MPI_Recv(&index, 1, MPI_UINT64_T, 0, kTagWork, comm_, MPI_STATUS_IGNORE),
                  "MPI_Recv of a run index from rank 0");
            {
              std::lock_guard lock(mutex);
              queue.push_back(static_cast<std::size_t>(index));
            }
            cv.notify_one();
            ++running;
          } else {
            Check(MPI_Recv(nullptr, 0, MPI_CHAR, 0, status.MPI_TAG, comm_, MPI_STATUS_IGNORE),
                  "MPI_Recv of stop from rank 0");
            ++stops;
          }
        }
        outbox.Pause(busy);
      }
    }
  }

  int threads_ = 1;
  int rank_ = 0;
  int size_ = 1;
  int total_workers_ = 0;
  bool owns_mpi_ = false;
  bool stopped_together_ = false;  // OnRoot's step failed, and every rank knows it
  MPI_Comm comm_ = MPI_COMM_NULL;
  std::vector<int> slots_;
  std::thread::id thread_;
};

}  // namespace

#pragma GCC diagnostic pop

std::unique_ptr<Engine> MakeMpiEngine(int threads_per_rank) {
  return std::make_unique<MpiEngine>(threads_per_rank);
}

#endif

}  // namespace dac::campaign
