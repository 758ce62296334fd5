// sim::CsvTable, the one numeric CSV reader (trajectory.csv, training logs, swarm_error.csv).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "sim/csv_table.hpp"

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name;
}

TEST(CsvTable, ReadsColumnsByNameAndNamesTheMissingOne) {
  const std::string path = tempPath("log.csv");
  std::ofstream(path) << "episode,env_steps,reward_mean\n0,500,-3.5\n1,1000,\n";
  const auto t = sim::CsvTable::read(path);
  EXPECT_EQ(t.rowCount(), 2u);
  EXPECT_DOUBLE_EQ(t.column("env_steps")[1], 1000.0);
  EXPECT_TRUE(std::isnan(t.column("reward_mean")[1]));
  try {
    t.column("reward");
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reward_mean"), std::string::npos)
        << "lists available columns";
  }
  std::remove(path.c_str());
}

TEST(CsvTable, RejectsARaggedRowAndText) {
  const std::string path = tempPath("ragged.csv");
  std::ofstream(path) << "a,b\n1,2\n3\n";
  EXPECT_THROW(sim::CsvTable::read(path), std::runtime_error);
  std::ofstream(path) << "a,b\n1,x\n";
  EXPECT_THROW(sim::CsvTable::read(path), std::runtime_error);
  std::remove(path.c_str());
}

TEST(CsvTable, NamesFileAndLineAndTrimsSpacesAndCr) {
  const std::string path = tempPath("lines.csv");
  std::ofstream(path) << "a, b\r\n 1 ,2\r\n\n3,4e0\n5,six\n";
  try {
    sim::CsvTable::read(path);
    FAIL() << "accepted 'six'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":5: not a number: 'six'"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << "a, b\r\n 1 ,2\r\n\n3,4e0\n";
  const auto t = sim::CsvTable::read(path);
  EXPECT_EQ(t.header()[1], "b");
  ASSERT_EQ(t.rowCount(), 2u);
  EXPECT_DOUBLE_EQ(t.at(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(t.at(1, 1), 4.0);
  std::remove(path.c_str());
}

}  // namespace
