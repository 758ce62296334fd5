// Zero heap allocations in the control step (docs/design.md#embedded-rules).
// This binary replaces the global operator new family and (on glibc) malloc/calloc/realloc
// with counting versions; counting is switched on only around the code under test.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "core_test_util.hpp"
#include "flight/core/auction.hpp"
#include "flight/core/flight_core.hpp"
#include "flight/core/safety_filter.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// Under AddressSanitizer the allocator belongs to ASan: replacing malloc would hand ASan
// blocks it never allocated. There only operator new is counted.
#if defined(__SANITIZE_ADDRESS__)
#define SWARM_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SWARM_ASAN 1
#endif
#endif

#if defined(__GLIBC__) && !defined(SWARM_ASAN)
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* malloc(size_t n) {
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  note();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  note();
  return __libc_realloc(p, n);
}
#define COUNTS_MALLOC 1
#endif

// operator new counts itself; it takes memory from the libc allocator directly so one
// `new` is one count even where malloc is counted too.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t n) {
  note();
#ifdef COUNTS_MALLOC
  void* p = __libc_malloc(n == 0 ? 1 : n);
#else
  void* p = std::malloc(n == 0 ? 1 : n);
#endif
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](size_t n) {
  return operator new(n);
}
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  return operator new(n);
}
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, size_t) noexcept {
  std::free(p);
}

namespace flight {
namespace {

struct Counting {
  Counting() {
    g_allocs = 0;
    g_counting = true;
  }
  ~Counting() { g_counting = false; }
  long count() const { return g_allocs.load(); }
};

TEST(NoAlloc, TheCounterWorks) {
  // Without this, a broken counter would make every test below pass vacuously.
  // volatile sinks: the pointers escape, so the compiler cannot elide the allocations.
  static int* volatile sink_new;
#ifdef COUNTS_MALLOC
  static void* volatile sink_malloc;
#endif
  long n = 0;
  {
    Counting c;
    sink_new = new int(3);
    delete sink_new;
#ifdef COUNTS_MALLOC
    sink_malloc = std::malloc(16);
    std::free(sink_malloc);
#endif
    n = c.count();
  }
#ifdef COUNTS_MALLOC
  EXPECT_EQ(n, 2);
#else
  EXPECT_EQ(n, 1);
#endif
}

TEST(NoAlloc, FlightCoreInitAndStepInActorMode) {
  const test::RandomActor a(test::gatDesc(256, 6, 16, 16), 1);
  const std::vector<uint8_t> file = test::makeWeightFile(a);
  ASSERT_FALSE(file.empty());
  static FlightCore core;  // static: how the MCU adapter holds it
  FlightCoreConfig cfg;
  cfg.uav_id = 0;
  // The neighbours below crowd the UAV, so the filter acts on most steps: without the
  // handover the actor (not the PID) flies every one of them, which is the path under test.
  cfg.safety_handover = false;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  long n = 0;
  {
    Counting c;
    ASSERT_EQ(core.init(cfg, file.data(), file.size()), Status::kOk);
    core.setSlot({0.3f, 0.0f, 1.0f});
    for (uint32_t k = 0; k < 2000; ++k) {
      for (int id = 1; id < 8; ++id) {
        NeighbourState nbs;
        nbs.id = id;
        nbs.pos_m = {u(rng), u(rng), 1.0f + 0.3f * u(rng)};
        core.updateNeighbour(nbs, k);
      }
      UavState s;
      s.pos_m = {0.1f * u(rng), 0.1f * u(rng), 1.0f};
      s.vel_m_s = {0.1f * u(rng), 0.0f, 0.0f};
      const StepOutput out = core.step(s, k);
      ASSERT_EQ(out.flags & kStepUsedPid, 0u);
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
}

TEST(NoAlloc, FlightCorePidModeAndFallback) {
  static FlightCore core;
  FlightCoreConfig cfg;
  cfg.mode = ControllerMode::kPid;
  long n = 0;
  {
    Counting c;
    ASSERT_EQ(core.init(cfg, nullptr, 0), Status::kOk);
    for (uint32_t k = 0; k < 1000; ++k) {
      UavState s;
      s.pos_m = {0.0f, 0.0f, k % 7 == 0 ? NAN : 1.0f};
      (void)core.step(s, k);
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
}

TEST(NoAlloc, AuctionAgentsAndObservationAndFloatActor) {
  static std::array<AuctionAgent, kMaxAgents> agents;
  std::array<Vec3f, 20> pos{};
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (auto& p : pos) p = {u(rng), u(rng), 1.0f};
  SlotArray slots{};
  const test::RandomActor a(test::mlpDesc(64), 2);
  const FloatTensors t = a.tensors();
  const Normalisation norm = test::realisticNorm();
  Observation raw = test::randomObservation(rng);
  long n = 0;
  {
    Counting c;
    ASSERT_EQ(formationSlots({}, 20, {0, 0, 1}, &slots), Status::kOk);
    AuctionResult r;
    ASSERT_EQ(runAuction(pos.data(), 20, slots.data(), {}, agents.data(), &r), Status::kOk);
    Action out{};
    ASSERT_EQ(actorForwardFloat(a.desc, t, norm, raw, &out), Status::kOk);
    n = c.count();
  }
  EXPECT_EQ(n, 0);
}

TEST(NoAlloc, SafetyFilterInitAndFilter) {
  static BvcFilter filter;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::array<NeighbourState, kMaxAgents> nb{};
  long n = 0;
  int projected = 0;
  {
    Counting c;
    ASSERT_EQ(filter.init(BvcConfig{}), Status::kOk);
    for (int k = 0; k < 2000; ++k) {
      for (int id = 0; id < kMaxAgents; ++id) {
        nb[id].id = id + 1;
        nb[id].pos_m = {2.0f * u(rng), 2.0f * u(rng), 1.0f + 0.3f * u(rng)};
      }
      BvcResult r;
      ASSERT_EQ(filter.filter({0.0f, 0.0f, 1.0f}, {0.3f * u(rng), 0.3f * u(rng), 0.0f},
                              {u(rng), u(rng), 1.0f}, nb.data(), kMaxAgents, 0, &r),
                Status::kOk);
      if (r.flags & kBvcProjected) ++projected;
    }
    n = c.count();
  }
  EXPECT_EQ(n, 0);
  EXPECT_GT(projected, 100);
}

}  // namespace
}  // namespace flight
