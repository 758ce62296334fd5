// A scenario applied to the Simbody swarm (sim/scenario_swarm.hpp), and the strict YAML
// helper as the parameter file reader uses it. The reader itself: tests/unit/sim.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "sim/scenario_swarm.hpp"

namespace {

TEST(SimScenario, ConfigHoldsEveryAddedUav) {
  const sim::Scenario s = sim::parseScenario(
      "uavs: 2\nsteps: 300\nevents:\n  - {step: 150, add: [1, 1, 1]}\n  - {step: 50, remove: 1}\n",
      "t.yaml");
  const sim::SimConfig c = sim::simConfigFor(s, [] {
    sim::SimConfig b;
    b.capacity = 1;
    return b;
  }());
  EXPECT_EQ(c.capacity, 3);
  EXPECT_EQ(c.uavs, 2);
  sim::SimConfig big;
  big.capacity = 10;
  EXPECT_EQ(sim::simConfigFor(s, big).capacity, 10) << "a larger base capacity is kept";
}

TEST(SimScenario, EventsApplyToTheSwarm) {
  const sim::Scenario s = sim::loadScenario("node-join");
  sim::Swarm swarm;
  swarm.reset(s.seed, sim::simConfigFor(s));
  EXPECT_EQ(sim::applyScenarioEvents(s, 199, swarm), 0);
  EXPECT_EQ(sim::applyScenarioEvents(s, 200, swarm), 1);
  EXPECT_EQ(swarm.liveCount(0), 6);
  EXPECT_TRUE(swarm.alive(0, 5));
}

TEST(SimScenario, QuadParamFileRejectsUnknownKeys) {
  const std::string path = ::testing::TempDir() + "/quad_bad.yaml";
  {
    std::ifstream in(std::string(SWARM_SOURCE_DIR) + "/configs/quad/crazyflie.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream out(path);
    out << text.str() << "propellers: 4\n";
  }
  try {
    sim::loadQuadParams(path);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("propellers: unknown key"), std::string::npos) << e.what();
  }
}

}  // namespace
