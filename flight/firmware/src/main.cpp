// Example firmware: what a Cortex-M4 flight controller does with the core, through the
// extern "C" facade a PX4 module or Crazyflie controller would use.
//   boot:  validate the embedded .qw (CRC, every field) and run its golden self-test;
//   loop:  kDemoSteps control steps on firmware::DemoScenario, one line per step with the
//          command's IEEE bits so the host can check them (tools/cross/host `check`);
//          then the same run in PID mode (the fallback controller);
//   bench: SysTick counts per step and per bare int8 inference. Under QEMU with
//          -icount shift=0 one instruction = 1 ns of virtual time, so ticks convert to
//          instructions; a loop of known length calibrates the ratio in the same run.
// Exit code (semihosting): 0 all good, 1 init/self-test failed, 3 fault.
#include <cstddef>
#include <cstdint>
#include <new>

#include "firmware/demo_scenario.hpp"
#include "flight/core/actor.hpp"
#include "flight/core/flight_c_api.h"
#include "flight/core/observation.hpp"
#include "flight/core/weight_file.hpp"
#include "semihosting.hpp"

extern "C" {
// From the per-image weights object (flight/firmware/CMakeLists.txt: .incbin of the .qw).
extern const uint8_t swarm_fw_weights[];
extern const uint8_t swarm_fw_weights_end[];
extern const char swarm_fw_image_name[];
extern uint32_t _sstack, _estack;
}

namespace {

using firmware::semihosting::Line;

constexpr uint32_t kStackPaint = 0xA5A5A5A5u;
constexpr uint32_t kCalibIterations = 100000u;  // 2 instructions each (subs + bne)
constexpr uint32_t kBenchInferences = 16u;

volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);

void startSysTick() {
  *kSystRvr = 0x00FFFFFFu;  // 24-bit down-counter, free-running, no interrupt
  *kSystCvr = 0u;
  *kSystCsr = 0x5u;  // ENABLE | CLKSOURCE = processor clock
}
uint32_t sysTick() {
  return *kSystCvr;
}
// Ticks from a to b (the counter counts down and wraps at 2^24).
uint32_t ticksBetween(uint32_t a, uint32_t b) {
  return (a - b) & 0x00FFFFFFu;
}

__attribute__((noinline)) uint32_t calibrationTicks() {
  uint32_t n = kCalibIterations;
  const uint32_t t0 = sysTick();
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
  return ticksBetween(t0, sysTick());
}

// Paints the unused part of the stack so its high-water mark can be read at the end.
__attribute__((noinline)) void paintStack() {
  uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* p = &_sstack; p + 16 < sp; ++p) *p = kStackPaint;
}
uint32_t stackUsedBytes() {
  const uint32_t* p = &_sstack;
  while (p < &_estack && *p == kStackPaint) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) -
                               reinterpret_cast<uintptr_t>(p));
}

// A second parsed actor, only for the bare-inference timing; in .bench_bss so the RAM
// figure of the deployable part does not count it (mps2_an386.ld).
alignas(flight::QuantisedActor) uint8_t g_bench_storage[sizeof(flight::QuantisedActor)]
    __attribute__((section(".bench_bss")));

// Flies firmware::DemoScenario through the facade, one `tag` line per step (the command's
// IEEE bits); returns the SysTick count of the control work. If bench_obs is given, it
// receives step 0's observation (the bare-inference benchmark input).
uint32_t runDemo(const char* tag, flight::Observation* bench_obs) {
  Line line;
  firmware::DemoScenario scenario;
  firmware::DemoStep s{};
  uint32_t ticks = 0;
  for (uint32_t k = 0; k < firmware::kDemoSteps; ++k) {
    scenario.next(k, &s);
    const uint32_t t0 = sysTick();
    for (int j = 0; j < s.neighbour_count; ++j)
      (void)swarm_flight_update_neighbour(&s.neighbours[j], k);
    if (s.new_slot) (void)swarm_flight_set_slot(s.slot_pos_m, 0.0f);
    const swarm_uav_state_t self = s.self;
    swarm_flight_output_t out;
    const int rc = swarm_flight_step(&self, k, &out);
    ticks += ticksBetween(t0, sysTick());
    line.str(tag)
        .str(" ")
        .u32(k)
        .str(" rc=")
        .i32(rc)
        .str(" flags=")
        .hex32(out.flags)
        .str(" n=")
        .i32(out.neighbour_count);
    for (float u : out.u) line.str(" ").f32bits(u);
    line.flush();
    if (k == 0u && bench_obs != nullptr) {
      flight::UavState st;
      for (int a = 0; a < 3; ++a) {
        st.pos_m[a] = s.self.pos_m[a];
        st.vel_m_s[a] = s.self.vel_m_s[a];
        st.omega_rad_s[a] = s.self.omega_rad_s[a];
      }
      for (int a = 0; a < 4; ++a) st.att_q[a] = s.self.att_q[a];
      flight::NeighbourState cand[firmware::kDemoCandidates];
      for (int j = 0; j < s.neighbour_count; ++j) {
        cand[j].id = s.neighbours[j].id;
        for (int a = 0; a < 3; ++a) {
          cand[j].pos_m[a] = s.neighbours[j].pos_m[a];
          cand[j].vel_m_s[a] = s.neighbours[j].vel_m_s[a];
        }
      }
      (void)flight::buildObservation(firmware::kDemoUavId, st, cand, s.neighbour_count,
                                     {s.slot_pos_m[0], s.slot_pos_m[1], s.slot_pos_m[2]},
                                     flight::Action{}, flight::ObservationConfig{}, bench_obs);
    }
  }
  return ticks;
}

}  // namespace

// Called by the reset handler (startup.cpp).
extern "C" int swarm_app_main() {
  paintStack();
  startSysTick();
  const size_t weights_size = static_cast<size_t>(swarm_fw_weights_end - swarm_fw_weights);
  Line line;
  line.str("BOOT image=").str(swarm_fw_image_name).str(" weights_bytes=").u32(weights_size).flush();

  swarm_flight_config_t config;
  swarm_flight_default_config(&config);
  config.uav_id = firmware::kDemoUavId;
  uint32_t t0 = sysTick();
  const int init_rc = swarm_flight_init(&config, swarm_fw_weights, weights_size);
  const uint32_t init_ticks = ticksBetween(t0, sysTick());
  line.str("INIT rc=")
      .i32(init_rc)
      .str(" ticks=")
      .u32(init_ticks)
      .str(" ")
      .str(swarm_flight_status_message(init_rc))
      .flush();
  if (init_rc != SWARM_FLIGHT_OK) return 1;  // refuse to fly
  const int self_rc = swarm_flight_self_test();
  line.str("SELFTEST rc=").i32(self_rc).str(" ").str(swarm_flight_status_message(self_rc)).flush();
  if (self_rc != SWARM_FLIGHT_OK) return 1;

  flight::Observation bench_obs{};
  const uint32_t step_ticks = runDemo("STEP", &bench_obs);
  auto* bench = new (g_bench_storage) flight::QuantisedActor();
  uint32_t actor_ticks = 0;
  if (flight::parseWeightFile(swarm_fw_weights, weights_size, bench, nullptr) ==
      flight::Status::kOk) {
    flight::Action u{};
    t0 = sysTick();
    for (uint32_t i = 0; i < kBenchInferences; ++i)
      (void)flight::actorForwardInt8(*bench, bench_obs, &u);
    actor_ticks = ticksBetween(t0, sysTick());
  }
  // The same run in PID mode (no weights): the fallback controller, bit for bit against
  // the host too. It runs inside every actor step as well (warm integrators), but only
  // its output here shows that its float math agrees.
  config.use_pid = 1;
  const int pid_rc = swarm_flight_init(&config, nullptr, 0);
  line.str("PIDINIT rc=").i32(pid_rc).str(" ").str(swarm_flight_status_message(pid_rc)).flush();
  if (pid_rc != SWARM_FLIGHT_OK) return 1;
  const uint32_t pid_ticks = runDemo("PID", nullptr);
  const uint32_t calib_ticks = calibrationTicks();
  line.str("BENCH calib_insns=")
      .u32(2u * kCalibIterations)
      .str(" calib_ticks=")
      .u32(calib_ticks)
      .str(" steps=")
      .u32(firmware::kDemoSteps)
      .str(" step_ticks=")
      .u32(step_ticks)
      .str(" inferences=")
      .u32(kBenchInferences)
      .str(" actor_ticks=")
      .u32(actor_ticks)
      .str(" init_ticks=")
      .u32(init_ticks)
      .str(" pid_step_ticks=")
      .u32(pid_ticks)
      .flush();
  line.str("STACK used_bytes=")
      .u32(stackUsedBytes())
      .str(" reserved_bytes=")
      .u32(static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) -
                                 reinterpret_cast<uintptr_t>(&_sstack)))
      .flush();
  line.str("DONE").flush();
  return 0;
}
