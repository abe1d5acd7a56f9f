#pragma once
/// MpiEngine — the campaign's Engine across the ranks of an MPI job (`mpirun -n N dac_campaign
/// SPEC`, or Slurm's `srun`), with dynamic load balancing: runs differ in cost, so rank 0 hands
/// out one run index at a time to whichever worker asks next.
///
/// Design. Every rank has `threads_per_rank` worker threads that simulate, and its main thread
/// (the one that constructed the engine) is the only one that calls MPI (MPI_THREAD_FUNNELED,
/// checked against what the library provides). On rank 0 the main thread is the dispatcher: it
/// answers the other ranks' requests from the list of pending indices and its own worker threads
/// take indices from the same list, so rank 0 computes too (2 ranks on 2 cores = 2 workers).
/// On ranks ≥ 1 the main thread keeps two request tokens per worker thread: one for the run the
/// thread computes, one for the run queued behind it, so in the steady state a thread starts its
/// next run at once instead of waiting for a round trip to rank 0. A finished run travels back to
/// rank 0 as its encoded RunResult (RunResult::Encode), which returns its token as a request for
/// the next index; rank 0 answers each request with an index or "stop" (which closes the token;
/// a rank stops when all its tokens are closed). Near the end (fewer indices left than workers)
/// rank 0 answers a request for a queued run with "stop", so the last runs go to idle threads
/// rather than into a queue. Rank 0 answers before it journals the result it received. The main
/// threads poll with MPI_Iprobe and wait between polls (20 µs growing to 5 ms while idle; a
/// finished local run wakes them at once) instead of blocking in MPI, whose waits spin: a
/// waiting rank does not take the core its workers need.
///
/// Only rank 0 calls the sink (is_root()); on the other ranks Run ignores `pending` (rank 0 reads
/// the journal and knows what is left) and returns when rank 0 has no more work. A run that
/// throws is reported as a failed result naming the rank. An MPI call that fails throws
/// std::runtime_error naming the rank, the call and MPI's error string.
///
/// OnRoot (engine.h) runs its step on rank 0 and broadcasts the outcome (MPI_Bcast of its error
/// text, empty when it succeeded): a failure there throws on every rank, the others naming rank
/// 0 and its error, and every rank stops by itself.
///
/// After a Run that completed on every rank, or an OnRoot whose failure every rank got, the
/// destructor calls MPI_Finalize; when it is destroyed by another exception it does not
/// (MPI_Finalize would wait for ranks that are still running), so the process exits with its
/// error and the launcher ends the other ranks.
///
/// Run and OnRoot must be called from the thread that constructed the engine.

#include <memory>

#include "dac/systems/analysis/campaign/engine.h"

namespace dac::campaign {

/// True if this process was started by an MPI launcher: OMPI_COMM_WORLD_SIZE (OpenMPI's mpirun),
/// PMI_SIZE / PMI_RANK (MPICH, Slurm's PMI2), PMIX_RANK (PMIx, Slurm's srun --mpi=pmix), or
/// SLURM_PROCID with SLURM_NTASKS > 1. Reads the environment only; never touches MPI.
bool LaunchedUnderMpi();

/// True if this build has MPI (CMake found it).
bool MpiAvailable();

/// Initialises MPI (MPI_Init_thread, MPI_THREAD_FUNNELED) and returns the engine of this rank.
/// `threads_per_rank` ≥ 1 worker threads on every rank. Throws std::runtime_error if the build
/// has no MPI, if MPI cannot start, if it provides less than MPI_THREAD_FUNNELED, or if the
/// launcher says it started N > 1 processes (OMPI_COMM_WORLD_SIZE, PMI_SIZE,
/// SLURM_STEP_NUM_TASKS) while MPI sees a job of 1: N singletons would each run the whole
/// campaign into the same files.
std::unique_ptr<Engine> MakeMpiEngine(int threads_per_rank);

}  // namespace dac::campaign
