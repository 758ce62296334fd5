// The scenario reader (library swarm_scenario, no Simbody): built-ins, the shipped files,
// shape names, and rejection of bad input with the offending key in a one-line message.
// What a scenario does to the Simbody swarm: tests/functional/sim/test_scenario_swarm.cpp.
#include <gtest/gtest.h>

#include <string>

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
  ASSERT_EQ(names.size(), 5u);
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
  for (const auto shape : {flight::FormationShape::kPolygon, flight::FormationShape::kLine,
                           flight::FormationShape::kV, flight::FormationShape::kGrid}) {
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
        BadCase{"steps: 0.5e3\n", "steps: must be an integer"}));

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
