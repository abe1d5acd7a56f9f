// campaign_mpi_probe — test support for campaign_mpi_test: drives the MPI engine directly under
// mpirun with runs of different cost, some of which throw (fault injection).
//
//   campaign_mpi_probe RUNS THREADS_PER_RANK
//
// Run i busy-waits 10 + 15·(i mod 4) ms and returns values {i, rank that ran it}; runs with
// i mod 5 = 3 throw "injected fault at run i". Rank 0 prints one line per result as its sink
// sees it, "result <index> <ok> <rank> <error>", then "root: <count> results, <workers>
// workers"; every rank prints "rank <r>: finalized <0|1>" after the engine is gone (1: it called
// MPI_Finalize).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#define OMPI_SKIP_MPICXX 1
#include <mpi.h>
// OpenMPI's handles (MPI_COMM_WORLD) are macros with C casts.
#pragma GCC diagnostic ignored "-Wold-style-cast"

#include "dac/systems/analysis/campaign/mpi_engine.h"

int main(int argc, char** argv) {
  namespace cp = dac::campaign;
  if (argc != 3) {
    std::fprintf(stderr, "usage: campaign_mpi_probe RUNS THREADS_PER_RANK\n");
    return 2;
  }
  const std::size_t runs = std::strtoul(argv[1], nullptr, 10);
  const int threads = std::atoi(argv[2]);
  int rank = -1;
  {
    auto engine = cp::MakeMpiEngine(threads);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    std::vector<std::size_t> pending;
    for (std::size_t i = 0; i < runs; ++i) pending.push_back(i);
    std::size_t count = 0;
    engine->Run(
        pending,
        [rank](std::size_t i) {
          const auto until = std::chrono::steady_clock::now() +
                             std::chrono::milliseconds(10 + 15 * static_cast<int>(i % 4));
          while (std::chrono::steady_clock::now() < until) {
          }
          if (i % 5 == 3) throw std::runtime_error("injected fault at run " + std::to_string(i));
          cp::RunResult r;
          r.index = i;
          r.values = {static_cast<double>(i), static_cast<double>(rank)};
          return r;
        },
        [&](const cp::RunResult& r) {
          ++count;
          const int by = r.values.size() == 2 ? static_cast<int>(r.values[1]) : -1;
          std::printf("result %zu %d %d %s\n", r.index, r.ok ? 1 : 0, by, r.error.c_str());
        });
    if (engine->is_root()) std::printf("root: %zu results, %d workers\n", count, engine->workers());
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  std::printf("rank %d: finalized %d\n", rank, finalized);
  return 0;
}
