// The extern "C" facade (flight_c_api.h) is a second door into FlightCore; these tests pin
// that it is the same door: same statuses, same flags, bit-identical commands. Built and
// run in the aarch64 preset (under qemu-aarch64), i.e. on the ABI a companion computer or
// a PX4 Linux target uses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "core_test_util.hpp"
#include "flight/core/flight_c_api.h"
#include "flight/core/flight_core.hpp"

namespace {

using flight::Status;

swarm_uav_state_t toC(const flight::UavState& s) {
  swarm_uav_state_t c{};
  for (int a = 0; a < 3; ++a) {
    c.pos_m[a] = s.pos_m[a];
    c.vel_m_s[a] = s.vel_m_s[a];
    c.omega_rad_s[a] = s.omega_rad_s[a];
  }
  for (int a = 0; a < 4; ++a) c.att_q[a] = s.att_q[a];
  return c;
}

class FlightCApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    actor_ = std::make_unique<flight::test::RandomActor>(flight::test::gatDesc(64), 11u);
    file_ = flight::test::makeWeightFile(*actor_);
    ASSERT_FALSE(file_.empty());
    swarm_flight_default_config(&config_);
    config_.uav_id = 2;
  }
  std::unique_ptr<flight::test::RandomActor> actor_;
  std::vector<uint8_t> file_;
  swarm_flight_config_t config_{};
};

TEST_F(FlightCApiTest, DefaultConfigIsTheCoreDefault) {
  const flight::FlightCoreConfig d{};
  swarm_flight_config_t c;
  std::memset(&c, 0xA5, sizeof c);
  swarm_flight_default_config(&c);
  EXPECT_EQ(c.uav_id, d.uav_id);
  EXPECT_EQ(c.use_pid, 0);
  EXPECT_EQ(c.neighbour_max_age_steps, d.neighbour_max_age_steps);
  EXPECT_EQ(c.dt_s, d.dt_s);
}

TEST_F(FlightCApiTest, InitValidatesAndSelfTests) {
  ASSERT_EQ(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);
  EXPECT_EQ(swarm_flight_initialised(), 1);
  EXPECT_EQ(swarm_flight_self_test(), SWARM_FLIGHT_OK);
}

TEST_F(FlightCApiTest, CorruptFileIsRefusedWithTheCoreStatus) {
  ASSERT_EQ(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);
  file_[file_.size() / 2] ^= 0x01;  // CRC no longer matches
  const int rc = swarm_flight_init(&config_, file_.data(), file_.size());
  EXPECT_EQ(rc, static_cast<int>(Status::kCrcMismatch));
  EXPECT_STREQ(swarm_flight_status_message(rc), flight::statusMessage(Status::kCrcMismatch));
  EXPECT_EQ(swarm_flight_initialised(), 0);
}

TEST_F(FlightCApiTest, StepBeforeInitReportsNotInitialisedAndHover) {
  file_[0] = 'X';  // bad magic: leaves the static core uninitialised
  ASSERT_NE(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);
  const swarm_uav_state_t s = toC(flight::UavState{});
  swarm_flight_output_t out;
  std::memset(&out, 0x7F, sizeof out);
  EXPECT_EQ(swarm_flight_step(&s, 0, &out), static_cast<int>(Status::kNotInitialised));
  for (float u : out.u) EXPECT_EQ(u, 0.0f);
  EXPECT_EQ(out.flags, SWARM_FLIGHT_STEP_SELF_STATE_INVALID);
}

TEST_F(FlightCApiTest, NullArgumentsAreInvalidArgument) {
  const int bad = static_cast<int>(Status::kInvalidArgument);
  EXPECT_EQ(swarm_flight_init(nullptr, file_.data(), file_.size()), bad);
  ASSERT_EQ(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);
  swarm_flight_output_t out{};
  const swarm_uav_state_t s = toC(flight::UavState{});
  EXPECT_EQ(swarm_flight_step(nullptr, 0, &out), bad);
  EXPECT_EQ(swarm_flight_step(&s, 0, nullptr), bad);
  EXPECT_EQ(swarm_flight_set_slot(nullptr, 0.0f), bad);
  EXPECT_EQ(swarm_flight_update_neighbour(nullptr, 0), bad);
}

TEST_F(FlightCApiTest, StatusMessageNeverNull) {
  for (int code : {-1, 0, 1, 25, 200}) EXPECT_NE(swarm_flight_status_message(code), nullptr);
  EXPECT_STRNE(swarm_flight_status_message(200), swarm_flight_status_message(0));
}

// The facade must add nothing: same inputs through the C door and through FlightCore give
// bit-identical commands, flags and neighbour counts over a run with neighbours coming and
// going.
TEST_F(FlightCApiTest, StepsMatchFlightCoreBitForBit) {
  flight::FlightCore ref;
  flight::FlightCoreConfig rc{};
  rc.uav_id = config_.uav_id;
  ASSERT_EQ(ref.init(rc, file_.data(), file_.size()), Status::kOk);
  ASSERT_EQ(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u1(-1.0f, 1.0f);
  const float slot[3] = {0.5f, -0.25f, 1.0f};
  ref.setSlot({slot[0], slot[1], slot[2]}, 0.0f);
  ASSERT_EQ(swarm_flight_set_slot(slot, 0.0f), SWARM_FLIGHT_OK);
  int saw_neighbours = 0;
  for (uint32_t k = 0; k < 200; ++k) {
    flight::UavState s;
    s.pos_m = {0.3f * u1(rng), 0.3f * u1(rng), 1.0f + 0.2f * u1(rng)};
    s.vel_m_s = {0.4f * u1(rng), 0.4f * u1(rng), 0.2f * u1(rng)};
    s.att_q = {1.0f, 0.05f * u1(rng), 0.05f * u1(rng), 0.3f * u1(rng)};
    s.omega_rad_s = {u1(rng), u1(rng), u1(rng)};
    if (k % 3 == 0) {  // broadcasts arrive at 1/3 of the control rate and age out
      for (int32_t id : {0, 1, 3, 4}) {
        flight::NeighbourState n;
        n.id = id;
        n.pos_m = {s.pos_m[0] + 1.2f * u1(rng), s.pos_m[1] + 1.2f * u1(rng), s.pos_m[2]};
        n.vel_m_s = {0.3f * u1(rng), 0.3f * u1(rng), 0.0f};
        swarm_neighbour_t c{
            n.id, {n.pos_m[0], n.pos_m[1], n.pos_m[2]}, {n.vel_m_s[0], n.vel_m_s[1], n.vel_m_s[2]}};
        EXPECT_EQ(ref.updateNeighbour(n, k), swarm_flight_update_neighbour(&c, k) == 0);
      }
    }
    const flight::StepOutput r = ref.step(s, k);
    const swarm_uav_state_t cs = toC(s);
    swarm_flight_output_t out{};
    ASSERT_EQ(swarm_flight_step(&cs, k, &out), SWARM_FLIGHT_OK);
    for (int a = 0; a < SWARM_FLIGHT_ACTION_DIM; ++a) {
      ASSERT_EQ(std::memcmp(&out.u[a], &r.u[a], sizeof(float)), 0) << "step " << k << " u" << a;
    }
    ASSERT_EQ(out.flags, r.flags) << "step " << k;
    ASSERT_EQ(out.neighbour_count, r.neighbour_count) << "step " << k;
    saw_neighbours += out.neighbour_count > 0 ? 1 : 0;
  }
  EXPECT_GT(saw_neighbours, 50);  // the run exercised the attention path
}

TEST_F(FlightCApiTest, NonFiniteSlotIsFlaggedOnTheNextStep) {
  ASSERT_EQ(swarm_flight_init(&config_, file_.data(), file_.size()), SWARM_FLIGHT_OK);
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f};
  ASSERT_EQ(swarm_flight_set_slot(bad, 0.0f), SWARM_FLIGHT_OK);
  const swarm_uav_state_t s = toC(flight::UavState{});
  swarm_flight_output_t out{};
  ASSERT_EQ(swarm_flight_step(&s, 0, &out), SWARM_FLIGHT_OK);
  EXPECT_NE(out.flags & SWARM_FLIGHT_STEP_SLOT_INVALID, 0u);
  ASSERT_EQ(swarm_flight_step(&s, 1, &out), SWARM_FLIGHT_OK);
  EXPECT_EQ(out.flags & SWARM_FLIGHT_STEP_SLOT_INVALID, 0u);
}

TEST_F(FlightCApiTest, PidModeFliesWithoutWeights) {
  config_.use_pid = 1;
  ASSERT_EQ(swarm_flight_init(&config_, nullptr, 0), SWARM_FLIGHT_OK);
  swarm_uav_state_t s = toC(flight::UavState{});
  s.pos_m[2] = 0.5f;
  const float slot[3] = {0.0f, 0.0f, 1.0f};
  ASSERT_EQ(swarm_flight_set_slot(slot, 0.0f), SWARM_FLIGHT_OK);
  swarm_flight_output_t out{};
  ASSERT_EQ(swarm_flight_step(&s, 0, &out), SWARM_FLIGHT_OK);
  EXPECT_NE(out.flags & SWARM_FLIGHT_STEP_USED_PID, 0u);
  // 0.5 m below the slot: every rotor speeds up (u > 0 is above hover).
  for (float u : out.u) EXPECT_GT(u, 0.0f);
}

}  // namespace
