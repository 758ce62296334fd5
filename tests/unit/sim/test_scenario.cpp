// The scenario reader (library swarm_scenario, no Simbody): built-ins, the shipped files,
// shape names, and rejection of bad input with the offending key in a one-line message.
// What a scenario does to the Simbody swarm: tests/functional/sim/test_scenario_swarm.cpp.
#include <gtest/gtest.h>

#include <string>

#include "sim/disturbance_yaml.hpp"
#include "sim/scenario.hpp"

namespace {

std::string errorOf(const std::string& yaml) {
  try {
    sim::parseScenario(yaml, "t.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SimScenario, BuiltinsMatchThePaperSetups) {
  const auto names = sim::builtinScenarioNames();
  ASSERT_EQ(names.size(), 6u);
  for (const char* n : {"formation", "line", "rectangle", "node-loss", "node-join"}) {
    const sim::Scenario s = sim::loadScenario(n);
    EXPECT_EQ(s.name, n);
    EXPECT_EQ(s.uavs, 5);
    EXPECT_DOUBLE_EQ(s.radius_m, 0.3);
    EXPECT_EQ(s.shape, flight::FormationShape::kPolygon);
    EXPECT_DOUBLE_EQ(s.waypoints.front().pos_m[2], 1.0);
  }
  const sim::Scenario loss = sim::loadScenario("node-loss");
  ASSERT_EQ(loss.events.size(), 1u);
  EXPECT_EQ(loss.events[0].kind, sim::ScenarioEvent::Kind::kRemove);
  EXPECT_EQ(loss.events[0].remove_id, 3);
  EXPECT_EQ(loss.events[0].step, 200);
  const sim::Scenario join = sim::loadScenario("node-join");
  ASSERT_EQ(join.events.size(), 1u);
  EXPECT_EQ(join.events[0].kind, sim::ScenarioEvent::Kind::kAdd);
  EXPECT_EQ(join.addCount(), 1);
  EXPECT_EQ(sim::loadScenario("rectangle").waypoints.size(), 5u);
  EXPECT_EQ(sim::loadScenario("line").waypoints.size(), 2u);
  // The paper's setups fly the nominal world.
  for (const char* n : {"formation", "line", "rectangle", "node-loss", "node-join"}) {
    EXPECT_FALSE(sim::loadScenario(n).disturbances.any()) << n;
  }
  const sim::Scenario layers = sim::loadScenario("layers");
  EXPECT_EQ(layers.shape, flight::FormationShape::kLayers);
  EXPECT_EQ(layers.layer_count, 2);
  EXPECT_DOUBLE_EQ(layers.layer_spacing_m, 0.25);
  EXPECT_TRUE(layers.disturbances.downwash);
}

TEST(SimScenario, DisturbanceBlockAsInTheSchema) {
  const sim::Scenario s = sim::parseScenario(
      "steps: 600\n"
      "disturbances:\n"
      "  downwash: true\n"
      "  ground_effect: true\n"
      "  wind_m_s: [1.5, 0.0, -0.25]\n"
      "  turbulence_sigma_m_s: 0.5\n"
      "  turbulence_length_m: 3\n"
      "  mass_scale_std: 0.1\n"
      "  thrust_scale_std: 0.05\n"
      "  motor_tau_scale_std: 0.02\n"
      "  drag_scale_std: 0.03\n"
      "  force_std_N: 0.01\n"
      "  state_noise: {pos_m: 0.005, vel_m_s: 0.02, att_rad: 0.02, rate_rad_s: 0.05}\n"
      "  state_delay_steps: 2\n"
      "  battery_sag: 0.1\n",
      "t.yaml");
  const sim::DisturbanceConfig& d = s.disturbances;
  EXPECT_TRUE(d.downwash);
  EXPECT_TRUE(d.ground_effect);
  EXPECT_DOUBLE_EQ(d.wind_m_s[0], 1.5);
  EXPECT_DOUBLE_EQ(d.wind_m_s[2], -0.25);
  EXPECT_DOUBLE_EQ(d.turbulence_sigma_m_s, 0.5);
  EXPECT_DOUBLE_EQ(d.turbulence_length_m, 3.0);
  EXPECT_DOUBLE_EQ(d.mass_scale_std, 0.1);
  EXPECT_DOUBLE_EQ(d.thrust_scale_std, 0.05);
  EXPECT_DOUBLE_EQ(d.motor_tau_scale_std, 0.02);
  EXPECT_DOUBLE_EQ(d.drag_scale_std, 0.03);
  EXPECT_DOUBLE_EQ(d.force_std_N, 0.01);
  EXPECT_DOUBLE_EQ(d.state_noise.pos_m, 0.005);
  EXPECT_DOUBLE_EQ(d.state_noise.vel_m_s, 0.02);
  EXPECT_DOUBLE_EQ(d.state_noise.att_rad, 0.02);
  EXPECT_DOUBLE_EQ(d.state_noise.rate_rad_s, 0.05);
  EXPECT_EQ(d.state_delay_steps, 2);
  EXPECT_DOUBLE_EQ(d.battery_sag, 0.1);
  EXPECT_EQ(d.battery_sag_steps, 600);  // the run's length
  // Written back, the block reads the same (swarm_eval's scenario.yaml re-flies in SITL).
  const sim::DisturbanceConfig back = sim::parseDisturbances(
      "b.yaml", YAML::Load(sim::disturbancesYaml(d))["disturbances"], "disturbances");
  EXPECT_EQ(sim::disturbancesYaml(back), sim::disturbancesYaml(d));
  EXPECT_EQ(back.wind_m_s, d.wind_m_s);
  EXPECT_EQ(back.state_delay_steps, 2);
  EXPECT_EQ(sim::disturbancesYaml(sim::DisturbanceConfig{}), "");
}

TEST(SimScenario, ShippedFilesLoadLikeTheBuiltins) {
  for (const std::string& n : sim::builtinScenarioNames()) {
    const std::string path = std::string(SWARM_SOURCE_DIR) + "/configs/scenarios/" + n + ".yaml";
    const sim::Scenario f = sim::loadScenario(path);
    const sim::Scenario b = sim::loadScenario(n);
    EXPECT_EQ(f.name, b.name);
    EXPECT_EQ(f.steps, b.steps);
    EXPECT_EQ(f.events.size(), b.events.size());
    EXPECT_EQ(f.waypoints.size(), b.waypoints.size());
  }
}

TEST(SimScenario, DefaultsAsDocumented) {
  const sim::Scenario s = sim::parseScenario("uavs: 3\n", "dir/my-mission.yaml");
  EXPECT_EQ(s.name, "my-mission");
  EXPECT_EQ(s.uavs, 3);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.steps, 800);
  EXPECT_DOUBLE_EQ(s.radius_m, 0.3);
  EXPECT_DOUBLE_EQ(s.reach_m, 0.15);
  ASSERT_EQ(s.waypoints.size(), 1u);
  EXPECT_EQ(s.waypoints[0].at_step, -1);
  EXPECT_TRUE(s.events.empty());
  EXPECT_TRUE(s.start_m.empty());
}

TEST(SimScenario, FullSchemaParses) {
  const sim::Scenario s = sim::parseScenario(R"(
name: x
uavs: 2
seed: 11
start: [[0, 0, 1], [0.5, 0, 1]]
shape: line
radius: 0.5
steps: 300
waypoints:
  - {pos: [0, 0, 1]}
  - {pos: [1, 0, 1], at_step: 100}
reach_m: 0.2
events:
  - {step: 150, add: [1, 1, 1]}
  - {step: 50, remove: 1}
  - {step: 160, remove: 2}
)",
                                             "t.yaml");
  EXPECT_EQ(s.shape, flight::FormationShape::kLine);
  ASSERT_EQ(s.start_m.size(), 2u);
  EXPECT_DOUBLE_EQ(s.start_m[1][0], 0.5);
  EXPECT_EQ(s.waypoints[1].at_step, 100);
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].step, 50);      // sorted by step
  EXPECT_EQ(s.events[2].remove_id, 2);  // UAV 2 exists: added at step 150
  EXPECT_EQ(s.addCount(), 1);
}

TEST(SimScenario, ShapeNamesAreTheSchemasAndRoundTrip) {
  for (const auto shape :
       {flight::FormationShape::kPolygon, flight::FormationShape::kLine, flight::FormationShape::kV,
        flight::FormationShape::kGrid, flight::FormationShape::kLayers}) {
    flight::FormationShape back = flight::FormationShape::kPolygon;
    ASSERT_TRUE(sim::shapeFromName(sim::toString(shape), &back)) << sim::toString(shape);
    EXPECT_EQ(back, shape);
    const std::string yaml = std::string("shape: ") + sim::toString(shape) + "\n";
    EXPECT_EQ(sim::parseScenario(yaml, "t.yaml").shape, shape);
  }
  EXPECT_STREQ(sim::toString(flight::FormationShape::kV), "v");
  flight::FormationShape out = flight::FormationShape::kGrid;
  EXPECT_FALSE(sim::shapeFromName("Polygon", &out));
  EXPECT_FALSE(sim::shapeFromName("", &out));
  EXPECT_EQ(out, flight::FormationShape::kGrid);
}

struct BadCase {
  const char* yaml;
  const char* must_contain;
};

class SimScenarioRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(SimScenarioRejects, WithTheKeyInOneLine) {
  const std::string err = errorOf(GetParam().yaml);
  ASSERT_FALSE(err.empty()) << "accepted: " << GetParam().yaml;
  EXPECT_NE(err.find(GetParam().must_contain), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  EXPECT_EQ(err.rfind("t.yaml", 0), 0u) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Table, SimScenarioRejects,
    ::testing::Values(
        BadCase{"uavs: 5\ncolour: red\n", "colour: unknown key"},
        BadCase{"uavs: 0\n", "uavs: value 0 out of range"},
        BadCase{"uavs: 65\n", "uavs: value 65 out of range"},
        BadCase{"uavs: five\n", "uavs: must be an integer"},
        BadCase{"radius: -0.3\n", "radius: value -0.3 out of range"},
        BadCase{"steps: 0\n", "steps: value 0 out of range"}, BadCase{"reach_m: 9\n", "reach_m"},
        BadCase{"shape: blob\n", "shape: unknown shape"},
        BadCase{"uavs: 2\nstart: [[0, 0, 1]]\n", "start: has 1 positions"},
        BadCase{"uavs: 1\nstart: [[5, 0, 1]]\n", "start[0]"},
        BadCase{"uavs: 1\nstart: [[0, 0, -1]]\n", "start[0]"},
        BadCase{"waypoints: []\n", "waypoints: must be a non-empty list"},
        BadCase{"waypoints:\n  - {pos: [0, 0, 1], speed: 2}\n", "waypoints[0].speed: unknown key"},
        BadCase{"waypoints:\n  - {pos: [0, 0]}\n", "waypoints[0].pos: must be a list of 3"},
        BadCase{"steps: 100\nwaypoints:\n  - {pos: [0, 0, 1], at_step: 101}\n",
                "waypoints[0].at_step: value 101 out of range"},
        BadCase{"steps: 100\nevents:\n  - {step: 100, remove: 1}\n", "events[0].step"},
        BadCase{"events:\n  - {step: 10}\n", "needs exactly one of 'remove' or 'add'"},
        BadCase{"events:\n  - {step: 10, remove: 1, add: [0, 0, 1]}\n", "needs exactly one"},
        BadCase{"uavs: 5\nevents:\n  - {step: 10, remove: 5}\n",
                "events[0].remove: UAV 5 does not exist"},
        BadCase{"events:\n  - {step: 10, add: [0, 0, 4]}\n", "events[0].add"},
        BadCase{"events:\n  - {step: 1, when: 2, remove: 0}\n", "events[0].when: unknown key"},
        BadCase{"uavs: [1\n", "YAML syntax error"}, BadCase{"- 1\n- 2\n", "must be a mapping"},
        // F5: the second value would be neither read nor range-checked.
        BadCase{"uavs: 3\nuavs: 70\n", "uavs: repeated key"},
        BadCase{"waypoints:\n  - {pos: [0, 0, 1], pos: [9, 9, 9]}\n",
                "waypoints[0].pos: repeated key"},
        // F1b: a non-scalar key used to escape as yaml-cpp's bare "bad conversion".
        BadCase{"? [a]\n: 1\n", "document: keys must be plain names"},
        BadCase{"events:\n  - {? {x: 1} : 2}\n", "events[0]: keys must be plain names"},
        // No truncation of fractions for integer keys.
        BadCase{"uavs: 1.9\n", "uavs: must be an integer, got '1.9'"},
        BadCase{"steps: 0.5e3\n", "steps: must be an integer"},
        // The layers shape and the disturbances block.
        BadCase{"layer_spacing_m: 0.2\n", "layer_spacing_m: only for shape: layers"},
        BadCase{"shape: layers\nlayer_count: 9\n", "layer_count: value 9 out of range"},
        BadCase{"shape: layers\nlayer_count: 1\n", "layer_count: value 1 out of range"},
        BadCase{"shape: layers\nradius: 0.2\nlayer_spacing_m: 0.4\n",
                "radius: must exceed (layer_count - 1) / 2 * layer_spacing_m"},
        BadCase{"disturbances:\n  gusts: true\n", "disturbances.gusts: unknown key"},
        BadCase{"disturbances:\n  wind_m_s: [11, 0, 0]\n", "disturbances.wind_m_s[0]: value 11"},
        BadCase{"disturbances:\n  wind_m_s: [1, 0]\n", "disturbances.wind_m_s: must be a list"},
        BadCase{"disturbances:\n  downwash: yes please\n", "disturbances.downwash: must be true"},
        BadCase{"disturbances:\n  turbulence_sigma_m_s: -0.1\n",
                "disturbances.turbulence_sigma_m_s: value -0.1 out of range"},
        BadCase{"disturbances:\n  mass_scale_std: 0.5\n", "disturbances.mass_scale_std: value 0.5"},
        BadCase{"disturbances:\n  state_noise: {pos_m: 0.01, yaw: 1}\n",
                "disturbances.state_noise.yaw: unknown key"},
        BadCase{"disturbances:\n  state_noise: {pos_m: .nan}\n", "disturbances.state_noise.pos_m"},
        BadCase{"disturbances:\n  state_delay_steps: 51\n",
                "disturbances.state_delay_steps: value 51"},
        BadCase{"disturbances:\n  battery_sag: 0.9\n", "disturbances.battery_sag: value 0.9"},
        BadCase{"disturbances:\n  battery_sag: 0.1\n  battery_sag: 0.2\n",
                "disturbances.battery_sag: repeated key"},
        BadCase{"disturbances: [1, 2]\n", "disturbances: must be a mapping"}));

// F1: raw input in a message (a quoted value, a yaml-cpp syntax error) is escaped, so the
// error stays one line and names the key.
TEST(SimScenario, RawInputInAnErrorIsEscapedToOneLine) {
  const struct {
    std::string yaml;
    const char* expected;
  } cases[] = {
      {"uavs: \"1\\n2\"\n", "t.yaml: uavs: must be an integer, got '1\\n2'"},
      {"uavs: 3\n\"a\\tb\\x01\\\\\": 1\n", "t.yaml: a\\tb\\x01\\\\: unknown key"},
      {"shape: \"\\xff\\r\"\n", "t.yaml: shape: unknown shape '\\xc3\\xbf\\r'"},
      {std::string("\xff\x00\n", 3), "t.yaml: YAML syntax error at line "},
  };
  for (const auto& c : cases) {
    const std::string err = errorOf(c.yaml);
    EXPECT_EQ(err.rfind(c.expected, 0), 0u) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    for (const char ch : err) {
      const auto b = static_cast<unsigned char>(ch);
      EXPECT_TRUE(b >= 0x20 && b < 0x7f) << "raw byte " << static_cast<int>(b) << " in: " << err;
    }
  }
}

TEST(SimScenario, UnknownNameListsTheBuiltins) {
  try {
    sim::loadScenario("no-such-scenario");
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unknown scenario 'no-such-scenario'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("node-join"), std::string::npos) << msg;
  }
}

}  // namespace
