#pragma once
// The MPI side of the sweep runner (compiled into sweep_mpi only, when CMake finds MPI).
// Rank 0 coordinates: it hands out point indices on request (dynamic, one at a time, so a
// rank that draws cheap points, say runs that stopped early, simply asks again), receives
// each finished point as one message (its JSON: doubles round-trip exactly), journals it
// and writes every file; it also runs --jobs points itself. Ranks > 0 run one point at a
// time and write nothing. Only the main thread of rank 0 calls MPI (MPI_THREAD_FUNNELED).
//
//   rank r > 0 -> 0: kTagResult, "" (ready), a PointResult's JSON text, or
//                    "!interrupted N": the rank received signal N during a point
//   0 -> rank r:     kTagAssign, int64 point index, or -1: stop
//
// A signal: mpirun passes SIGINT / SIGTERM to every rank. A rank > 0 records it (quietly),
// ends its point at the next poll and says so; rank 0 takes it as its own (a signal sent
// to one worker rank stops the whole sweep), cleans up, reports, then ends every rank with
// MPI_Abort. No rank dies of the first signal itself: mpirun would then stop the others,
// rank 0 perhaps before it removed its staging folder and said what it kept.

#include "scenarios/sweep/sweep_runner.hpp"

#include <mpi.h>

#include <vector>

namespace fbsim::scenario::sweep::mpi {

inline constexpr int kTagResult = 11;
inline constexpr int kTagAssign = 12;
inline constexpr const char* kInterruptedPrefix = "!interrupted ";

class MpiRemoteWorkers final : public RemoteWorkers {
 public:
  MpiRemoteWorkers(int ranks, std::size_t metric_count);
  void poll(PointDispenser& dispenser, const std::function<void(PointResult)>& sink) override;
  [[nodiscard]] std::size_t outstanding() const override;
  /// After the last point: tells every rank still waiting to stop (blocking).
  void finish();

 private:
  int ranks_;
  std::size_t metric_count_;
  std::vector<char> busy_, stopped_;
};

/// The loop of a rank > 0: asks for points, runs them, sends them back, until told to stop.
/// Returns 0, or the signal that interrupted a point (after rank 0 was told and answered).
int workerLoop(const PreparedSweep& sweep, bool keep_summaries);

}  // namespace fbsim::scenario::sweep::mpi
