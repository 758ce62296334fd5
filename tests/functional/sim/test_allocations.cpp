// Heap use of Swarm::step(). sim's own code allocates nothing per step (buffers are sized in
// reset()); Simbody 3.7's integrators allocate small temporaries internally (about 116 per
// step plus ~12 per body, measured), which we cannot remove without patching Simbody. So the
// test pins what we control: the count per step is constant over time and topology events
// (remove/add/crash) add none.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "sim/swarm.hpp"
#include "sim_test_util.hpp"

namespace {
std::atomic<long long> g_allocs{0};
}

// The whole non-aligned family is replaced, not just operator new(size_t): every block the
// replaced deletes free() must come from these news' malloc(). With only the plain new
// replaced, libstdc++'s nothrow new (std::stable_sort's get_temporary_buffer, via
// sim::parseScenario) was served by ASan's own operator new and then freed here:
// ASan alloc-dealloc-mismatch, finding F11 (docs/reliability.md). The align_val_t forms
// stay the library's (or ASan's) on both sides.
namespace {
void* countedAlloc(std::size_t n) noexcept {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
}  // namespace

// GCC -O1 and up inlines these deletes into gtest and then sees free() of a `new` result.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (void* p = countedAlloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = countedAlloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return countedAlloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return countedAlloc(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace {

long long allocsDuring(sim::Swarm& swarm, const std::vector<sim::Action>& a, int steps) {
  const long long before = g_allocs.load();
  for (int i = 0; i < steps; ++i) swarm.step(a);
  return g_allocs.load() - before;
}

TEST(SimAllocations, PerStepCountIsConstantAndEventsAddNone) {
  sim::SimConfig c;
  c.uavs = 5;
  c.capacity = 8;
  c.groups = 2;
  sim::Swarm swarm;
  swarm.reset(4, c);
  const auto a = simtest::actions(swarm, {0.001f, 0.0f, 0.0f, 0.0f});
  allocsDuring(swarm, a, 5);  // warm-up
  const long long one = allocsDuring(swarm, a, 1);
  EXPECT_EQ(allocsDuring(swarm, a, 10), 10 * one);
  // Topology events: no allocation in the call itself nor in the step that follows.
  const long long before = g_allocs.load();
  swarm.removeUav(0, 2);
  const int id = swarm.addUav(1, {1.0, 1.0, 1.0});
  EXPECT_EQ(g_allocs.load() - before, 0);
  EXPECT_EQ(id, 5);
  EXPECT_EQ(allocsDuring(swarm, a, 1), one);
  std::printf("heap allocations per step (2 groups x 8 bodies): %lld, all inside Simbody\n", one);
}

}  // namespace
