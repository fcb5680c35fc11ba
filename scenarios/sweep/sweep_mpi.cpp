#include "scenarios/sweep/sweep_mpi.hpp"

#include "scenarios/common/interrupt.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace fbsim::scenario::sweep::mpi {

namespace {

std::string receiveText(int source, MPI_Status& status) {
  MPI_Status probe;
  MPI_Probe(source, kTagResult, MPI_COMM_WORLD, &probe);
  int count = 0;
  MPI_Get_count(&probe, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, probe.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, &status);
  return text;
}

void sendIndex(int rank, std::int64_t index) {
  long long v = index;
  MPI_Send(&v, 1, MPI_LONG_LONG, rank, kTagAssign, MPI_COMM_WORLD);
}

}  // namespace

MpiRemoteWorkers::MpiRemoteWorkers(int ranks, std::size_t metric_count)
    : ranks_(ranks),
      metric_count_(metric_count),
      busy_(static_cast<std::size_t>(ranks), 0),
      stopped_(static_cast<std::size_t>(ranks), 0) {
  stopped_[0] = 1;  // rank 0 is the coordinator
}

void MpiRemoteWorkers::poll(PointDispenser& dispenser, const std::function<void(PointResult)>& sink) {
  for (;;) {
    int flag = 0;
    MPI_Status probe;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &probe);
    if (!flag) return;
    MPI_Status status;
    const std::string text = receiveText(probe.MPI_SOURCE, status);
    const int src = status.MPI_SOURCE;
    if (text.rfind(kInterruptedPrefix, 0) == 0) {
      // The rank's point was stopped by a signal: the sweep stops as if rank 0 had it.
      noteInterrupt(std::stoi(text.substr(std::string(kInterruptedPrefix).size())));
      busy_[static_cast<std::size_t>(src)] = 0;
      stopped_[static_cast<std::size_t>(src)] = 1;
      sendIndex(src, -1);
      continue;
    }
    if (!text.empty()) {
      PointResult r = pointResultFromJson(parseJsonText(text, "the result message of rank " + std::to_string(src)),
                                          metric_count_);
      busy_[static_cast<std::size_t>(src)] = 0;
      sink(std::move(r));
    }
    if (const auto next = dispenser.take()) {
      busy_[static_cast<std::size_t>(src)] = 1;
      sendIndex(src, *next);
    } else {
      stopped_[static_cast<std::size_t>(src)] = 1;
      sendIndex(src, -1);
    }
  }
}

std::size_t MpiRemoteWorkers::outstanding() const {
  std::size_t n = 0;
  for (char b : busy_) n += b != 0;
  return n;
}

void MpiRemoteWorkers::finish() {
  for (int r = 1; r < ranks_; ++r) {
    if (stopped_[static_cast<std::size_t>(r)]) continue;
    MPI_Status status;
    (void)receiveText(r, status);  // its "ready" (every point has been received)
    sendIndex(r, -1);
    stopped_[static_cast<std::size_t>(r)] = 1;
  }
}

int workerLoop(const PreparedSweep& sweep, bool keep_summaries) {
  std::string message;  // "" = ready for the first point
  int signal = 0;
  for (;;) {
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
    long long index = -1;
    // Rank 0 answers every message; after an interruption it may instead end every rank.
    MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0 || signal != 0) return signal;
    if (index >= static_cast<long long>(sweep.points.size())) throw std::runtime_error("sweep: rank 0 sent a point out of range");
    try {
      throwIfInterrupted();
      PointResult r = sweep.scenario->run(sweep.patches[static_cast<std::size_t>(index)], keep_summaries);
      r.index = index;
      message = toJson(r).dump();
    } catch (const Interrupted& e) {
      signal = e.signal();
      message = kInterruptedPrefix + std::to_string(signal);
    }
  }
}

}  // namespace fbsim::scenario::sweep::mpi
