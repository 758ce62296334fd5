// Formation geometry (virtual structure) and the swarm error helper.
#include <gtest/gtest.h>

#include <cmath>

#include "flight/core/formation.hpp"

namespace flight {
namespace {

float dist(const Vec3f& a, const Vec3f& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

Vec3f centroid(const SlotArray& s, int n) {
  Vec3f c{};
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) c[a] += s[i][a] / static_cast<float>(n);
  return c;
}

TEST(Formation, SingleUavSitsAtTheCentre) {
  SlotArray s{};
  ASSERT_EQ(formationSlots({}, 1, {0.5f, -0.5f, 1.0f}, &s), Status::kOk);
  EXPECT_EQ(s[0], (Vec3f{0.5f, -0.5f, 1.0f}));
  EXPECT_EQ(formationRadius({}, 1), 0.0f);
}

TEST(Formation, TwoUavsAreTwoRApartAroundTheCentre) {
  SlotArray s{};
  FormationSpec spec;
  spec.size_m = 0.3f;
  ASSERT_EQ(formationSlots(spec, 2, {0, 0, 1}, &s), Status::kOk);
  EXPECT_NEAR(dist(s[0], s[1]), 0.6f, 1e-6f);
  EXPECT_NEAR(centroid(s, 2)[0], 0.0f, 1e-6f);
}

TEST(Formation, PolygonIsRegularForEveryCount) {
  FormationSpec spec;
  spec.size_m = 0.3f;
  const Vec3f c{1.0f, -1.0f, 1.5f};
  for (int n = 3; n <= kMaxAgents; ++n) {
    SlotArray s{};
    ASSERT_EQ(formationSlots(spec, n, c, &s), Status::kOk) << n;
    const float side = 2.0f * 0.3f * std::sin(3.14159265f / static_cast<float>(n));
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(dist(s[k], c), 0.3f, 1e-5f);
      EXPECT_NEAR(dist(s[k], s[(k + 1) % n]), side, 1e-5f) << "n=" << n << " k=" << k;
      EXPECT_EQ(s[k][2], 1.5f);
    }
    const Vec3f m = centroid(s, n);
    EXPECT_NEAR(dist(m, c), 0.0f, 1e-5f);
    std::array<Vec3f, kMaxAgents> p{};
    for (int k = 0; k < n; ++k) p[k] = s[k];
    EXPECT_NEAR(swarmError(p.data(), n, formationRadius(spec, n)), 0.0f, 1e-5f);
  }
}

TEST(Formation, FourIsASquareFiveAPentagonSixAHexagon) {
  FormationSpec spec;
  spec.size_m = 0.3f;
  SlotArray s{};
  ASSERT_EQ(formationSlots(spec, 4, {0, 0, 1}, &s), Status::kOk);
  EXPECT_NEAR(dist(s[0], s[2]), dist(s[1], s[3]), 1e-6f);  // equal diagonals
  EXPECT_NEAR(dist(s[0], s[1]), 0.3f * std::sqrt(2.0f), 1e-6f);
  ASSERT_EQ(formationSlots(spec, 6, {0, 0, 1}, &s), Status::kOk);
  EXPECT_NEAR(dist(s[0], s[1]), 0.3f, 1e-6f);  // hexagon side = R
  ASSERT_EQ(formationSlots(spec, 5, {0, 0, 1}, &s), Status::kOk);
  EXPECT_NEAR(dist(s[0], s[2]) / dist(s[0], s[1]), 1.6180340f, 1e-5f);  // golden ratio
}

TEST(Formation, HeadingRotatesTheShape) {
  FormationSpec spec;
  spec.heading_rad = 1.5707963f;
  SlotArray s{};
  ASSERT_EQ(formationSlots(spec, 3, {0, 0, 1}, &s), Status::kOk);
  EXPECT_NEAR(s[0][0], 0.0f, 1e-6f);
  EXPECT_NEAR(s[0][1], 0.3f, 1e-6f);
}

class OtherShapes : public ::testing::TestWithParam<FormationShape> {};

TEST_P(OtherShapes, CentredAndNoTwoSlotsCloserThanTheSpacing) {
  FormationSpec spec;
  spec.shape = GetParam();
  spec.size_m = 0.4f;
  const Vec3f c{-1.0f, 2.0f, 1.0f};
  for (int n = 1; n <= kMaxAgents; ++n) {
    SlotArray s{};
    ASSERT_EQ(formationSlots(spec, n, c, &s), Status::kOk);
    EXPECT_NEAR(dist(centroid(s, n), c), 0.0f, 1e-4f) << n;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        EXPECT_GE(dist(s[i], s[j]), 0.4f - 1e-4f) << n << " " << i << " " << j;
  }
}

INSTANTIATE_TEST_SUITE_P(All, OtherShapes,
                         ::testing::Values(FormationShape::kLine, FormationShape::kV,
                                           FormationShape::kGrid));

TEST(Formation, LineIsColinearWithEqualSpacing) {
  FormationSpec spec;
  spec.shape = FormationShape::kLine;
  spec.size_m = 0.5f;
  SlotArray s{};
  ASSERT_EQ(formationSlots(spec, 4, {0, 0, 1}, &s), Status::kOk);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s[k][0], 0.0f, 1e-6f);
  for (int k = 0; k + 1 < 4; ++k) EXPECT_NEAR(dist(s[k], s[k + 1]), 0.5f, 1e-6f);
}

TEST(Formation, RejectsBadArguments) {
  SlotArray s{};
  FormationSpec spec;
  EXPECT_EQ(formationSlots(spec, 0, {0, 0, 1}, &s), Status::kInvalidArgument);
  EXPECT_EQ(formationSlots(spec, kMaxAgents + 1, {0, 0, 1}, &s), Status::kInvalidArgument);
  EXPECT_EQ(formationSlots(spec, 3, {NAN, 0, 1}, &s), Status::kNonFiniteInput);
  spec.size_m = 0.0f;
  EXPECT_EQ(formationSlots(spec, 3, {0, 0, 1}, &s), Status::kInvalidArgument);
  spec.size_m = 0.3f;
  spec.shape = static_cast<FormationShape>(99);
  EXPECT_EQ(formationSlots(spec, 3, {0, 0, 1}, &s), Status::kInvalidArgument);
}

TEST(SwarmError, MatchesTheFormulaOnAKnownCase) {
  // Four UAVs on a square of circumradius 0.6 evaluated against R = 0.3: E = 0.3.
  const Vec3f p[4] = {{0.6f, 0, 1}, {0, 0.6f, 1}, {-0.6f, 0, 1}, {0, -0.6f, 1}};
  EXPECT_NEAR(swarmError(p, 4, 0.3f), 0.3f, 1e-6f);
  // One UAV displaced: centroid moves too, so compute by hand.
  const Vec3f q[2] = {{0, 0, 1}, {1, 0, 1}};  // centroid (0.5,0,1): distances 0.5, 0.5
  EXPECT_NEAR(swarmError(q, 2, 0.3f), 0.2f, 1e-6f);
  EXPECT_EQ(swarmError(p, 0, 0.3f), 0.0f);
}

TEST(SwarmError, TheToolsDoubleIsTheSameFormula) {
  // The host tools' double E (the metrics, swarm_ground): the same cases in double, exact to
  // double rounding, and within float rounding of the float E on scattered points.
  const std::array<double, 3> p[4] = {{0.6, 0, 1}, {0, 0.6, 1}, {-0.6, 0, 1}, {0, -0.6, 1}};
  EXPECT_NEAR(swarmError(p, 4, 0.3), 0.3, 1e-15);
  const std::array<double, 3> q[2] = {{2, 2, 1}, {3, 2, 1}};
  EXPECT_NEAR(swarmError(q, 2, 0.3), 0.2, 1e-15);
  EXPECT_EQ(swarmError(p, 0, 0.3), 0.0);
  EXPECT_EQ(swarmError(static_cast<const std::array<double, 3>*>(nullptr), 3, 0.3), 0.0);
  const Vec3f s[5] = {{-1.2f, -0.8f, 0.6f},
                      {0.9f, -1.1f, 1.3f},
                      {1.1f, 0.7f, 0.8f},
                      {-0.3f, 1.2f, 1.1f},
                      {-1.0f, 0.3f, 1.4f}};
  std::array<double, 3> sd[5];
  for (int i = 0; i < 5; ++i) sd[i] = {s[i][0], s[i][1], s[i][2]};
  EXPECT_NEAR(swarmError(sd, 5, 0.3), static_cast<double>(swarmError(s, 5, 0.3f)), 1e-6);
}

// Layers: polygons stacked spacing apart, vertices above each other, every slot R from the
// centre, so the paper's E is 0 in formation.
TEST(Formation, LayersStackPolygonsOnTheSphereOfRadiusR) {
  FormationSpec spec;
  spec.shape = FormationShape::kLayers;
  spec.size_m = 0.35f;
  spec.layer_spacing_m = 0.25f;
  spec.layer_count = 2;
  SlotArray s{};
  const Vec3f c{0.5f, -0.5f, 1.2f};
  ASSERT_EQ(formationSlots(spec, 8, c, &s), Status::kOk);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(dist(s[k], c), 0.35f, 1e-5f) << k;
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(s[k][2], 1.2f - 0.125f, 1e-5f);      // lower layer
    EXPECT_NEAR(s[k + 4][2], 1.2f + 0.125f, 1e-5f);  // upper layer, directly above
    EXPECT_NEAR(s[k + 4][0], s[k][0], 1e-5f);
    EXPECT_NEAR(s[k + 4][1], s[k][1], 1e-5f);
  }
  EXPECT_NEAR(swarmError(s.data(), 8, formationRadius(spec, 8)), 0.0f, 1e-5f);
  // Three layers: the middle one at the centre's altitude with the full radius.
  spec.layer_count = 3;
  ASSERT_EQ(formationSlots(spec, 9, c, &s), Status::kOk);
  EXPECT_NEAR(s[3][2], 1.2f, 1e-5f);
  EXPECT_NEAR(std::hypot(s[3][0] - c[0], s[3][1] - c[1]), 0.35f, 1e-5f);
  // Refused: the layers do not fit inside R, no layers, too many, a bad spacing.
  spec.size_m = 0.25f;
  EXPECT_EQ(formationSlots(spec, 9, c, &s), Status::kInvalidArgument);
  spec.size_m = 0.35f;
  for (const int bad : {0, kMaxLayerCount + 1}) {
    spec.layer_count = bad;
    EXPECT_EQ(formationSlots(spec, 9, c, &s), Status::kInvalidArgument) << bad;
  }
  spec.layer_count = 2;
  spec.layer_spacing_m = -0.1f;
  EXPECT_EQ(formationSlots(spec, 8, c, &s), Status::kInvalidArgument);
}

}  // namespace
}  // namespace flight
