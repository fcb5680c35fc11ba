// No heap allocation on the step path (issue 11): the Stewart platform's Bullet step, the
// loop projection and data.csv's rows, after a warm-up, allocate nothing. The test
// executable interposes glibc's allocation functions and counts the calls made while
// counting is on (every thread: the CsvWriter's writer too; Bullet's and Eigen's
// allocations go through malloc as well).

#include "engine/stewart_model.hpp"
#include "engine/world.hpp"
#include "scenarios/common/output.hpp"

#include <gtest/gtest.h>

#include "stewart_test_support.hpp"
#include "test_support.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FBSIM_COUNT_ALLOCATIONS 0  // the sanitizers own malloc
#else
#define FBSIM_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void countOne() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if FBSIM_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  countOne();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  countOne();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  countOne();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  countOne();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  countOne();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  countOne();
  void* p = __libc_memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace fbsim::engine {
namespace {

using control::StewartVector6;
using fbsim::testing::stewartPreset;

// Counts the allocations of `body` run while counting is on.
template <class F>
long allocationsOf(F&& body) {
  g_allocations.store(0);
  g_counting.store(true);
  body();
  g_counting.store(false);
  return g_allocations.load();
}

struct Setting {
  const char* name;
  ConstraintSolverType solver;
  SolverRowAlgebra rows;
};

TEST(StepAllocations, CountingSeesAnAllocation) {
  // The counter itself: a vector's growth and an Eigen dynamic matrix are counted.
  if (!FBSIM_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build: malloc not interposed";
  std::vector<double> v;
  EXPECT_GE(allocationsOf([&] { v.assign(1000, 1.0); }), 1);
  Eigen::MatrixXd M;
  EXPECT_GE(allocationsOf([&] { M.setZero(20, 20); }), 1);
}

TEST(StepAllocations, StewartStepProjectionAndCsvRowsAllocateNothing) {
  if (!FBSIM_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build: malloc not interposed";
  const auto g = stewartPreset("mathworks");
  const fbsim::testing::TempDir tmp;
  for (const Setting& s : {Setting{"sequential impulse, explicit rows", ConstraintSolverType::kSequentialImpulse,
                                   SolverRowAlgebra::kExplicit},
                           Setting{"sequential impulse, Bullet's rows", ConstraintSolverType::kSequentialImpulse,
                                   SolverRowAlgebra::kBullet},
                           Setting{"direct", ConstraintSolverType::kDirect, SolverRowAlgebra::kBullet},
                           Setting{"direct, explicit rows (the scenario's default)", ConstraintSolverType::kDirect,
                                   SolverRowAlgebra::kExplicit}}) {
    WorldConfig wc;
    wc.solver = s.solver;
    wc.solver_iterations = 5;
    wc.erp = 0.8;
    wc.max_applied_impulse = 1e9;
    World world(wc);
    StewartModelOptions mo;
    mo.solver_rows = s.rows;
    StewartModel model(g, world, mo);
    StewartVector6 qdot;
    qdot << 0.1, -0.05, 0.08, 0.2, -0.1, 0.15;
    model.setTaskState(StewartVector6::Zero(), qdot);
    const StewartVector6 L0 = model.legLengths();
    scenario::CsvWriter csv(tmp.path() / (std::string(s.name) + ".csv"), std::vector<std::string>(37, "x"));
    std::vector<double> row(37, 0.0);
    double max_loop_error = 0.0;
    auto step = [&] {
      // A PD on each leg towards its start length (fixed-size algebra), Bullet's step, the
      // projection, one data.csv row.
      const StewartVector6 F = -2e4 * (model.legLengths() - L0) - 2e3 * model.legRates();
      model.addLegForces(F);
      world.step();
      const LoopProjectionReport rep = model.projectLoops(LoopProjection::kPositionsAndVelocities);
      max_loop_error = std::max(max_loop_error, rep.position_error_after);
      for (std::size_t i = 0; i < row.size(); ++i) row[i] = world.time() + static_cast<double>(i);
      csv.row(row);
    };
    for (int k = 0; k < 300; ++k) step();  // warm-up: every buffer and the writer's blocks sized
    const long allocations = allocationsOf([&] {
      for (int k = 0; k < 600; ++k) step();
    });
    EXPECT_EQ(allocations, 0) << s.name;
    EXPECT_LT(max_loop_error, 1e-12) << s.name;  // the steps did close the loops
    csv.close();
  }
}

}  // namespace
}  // namespace fbsim::engine
