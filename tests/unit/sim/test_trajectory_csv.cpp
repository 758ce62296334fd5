// trajectory.csv writer/reader round trip and header check.
#include <gtest/gtest.h>

#include <fstream>

#include "sim/trajectory_csv.hpp"

namespace {

TEST(TrajectoryCsv, RoundTripsExactly) {
  const std::string path = ::testing::TempDir() + "/traj.csv";
  sim::TrajectoryRow r;
  r.step = 123;
  r.time_s = 1.23;
  r.id = 4;
  r.alive = true;
  r.pos_m = {0.1, -0.2, 1.0 / 3.0};
  r.vel_m_s = {1e-17, -2.5, 3.0};
  r.quat_wxyz = {0.9, 0.1, -0.3, 0.2};
  r.roll_rad = 0.01;
  r.pitch_rad = -0.02;
  r.yaw_rad = 3.0;
  r.omega_rad_s = {0.5, 0.25, -0.125};
  r.u = {0.5, -1.0, 0.25, 0.1f};
  r.slot = 2;
  {
    sim::TrajectoryCsvWriter w(path);
    w.write(r);
    r.id = 5;
    r.alive = false;
    r.slot = -1;
    w.write(r);
  }
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "step,time_s,id,alive,px,py,pz,vx,vy,vz,qw,qx,qy,qz,roll,pitch,yaw,wx,wy,wz,"
            "u0,u1,u2,u3,slot");
  const auto rows = sim::readTrajectoryCsv(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].step, 123u);
  EXPECT_EQ(rows[0].id, 4);
  EXPECT_TRUE(rows[0].alive);
  EXPECT_EQ(rows[0].pos_m, (std::array<double, 3>{0.1, -0.2, 1.0 / 3.0}));
  EXPECT_EQ(rows[0].vel_m_s[0], 1e-17);
  EXPECT_EQ(rows[0].quat_wxyz[2], -0.3);
  EXPECT_EQ(rows[0].omega_rad_s[2], -0.125);
  EXPECT_EQ(rows[0].u[3], static_cast<double>(0.1f));
  EXPECT_EQ(rows[0].slot, 2);
  EXPECT_EQ(rows[1].slot, -1);
  EXPECT_FALSE(rows[1].alive);
}

TEST(TrajectoryCsv, RejectsWrongHeaderAndBadRows) {
  const std::string path = ::testing::TempDir() + "/bad.csv";
  {
    std::ofstream out(path);
    out << "step,time,id\n1,2,3\n";
  }
  EXPECT_THROW(sim::readTrajectoryCsv(path), std::runtime_error);
  {
    std::ofstream out(path);
    out << sim::trajectoryCsvHeader() << "\n1,2,3\n";
  }
  try {
    sim::readTrajectoryCsv(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":2: 3 cells, header has 25"), std::string::npos)
        << e.what();
  }
  {
    // A NaN id would be undefined behaviour in the cast to int: refused, naming the column.
    std::ofstream out(path);
    out << sim::trajectoryCsvHeader()
        << "\n1,0.01,nan,1,0,0,1,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0,0,2\n";
  }
  try {
    sim::readTrajectoryCsv(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("row 1: id is not a whole number"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(sim::readTrajectoryCsv(path + ".missing"), std::runtime_error);
}

}  // namespace
