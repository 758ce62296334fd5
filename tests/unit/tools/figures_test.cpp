// What the figures show, checked on the rendered pixels of synthetic runs.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "metrics/run_metrics.hpp"
#include "plot/axes.hpp"
#include "plot/figures.hpp"
#include "synthetic_run.hpp"

namespace {

int pixelsNear(const cv::Mat& img, const cv::Scalar& bgr, double tol) {
  cv::Mat mask;
  cv::inRange(img, bgr - cv::Scalar(tol, tol, tol), bgr + cv::Scalar(tol, tol, tol), mask);
  return cv::countNonZero(mask);
}

sim::Scenario flightScenario() {
  sim::Scenario s;
  s.radius_m = 0.3;
  s.waypoints = {{{0.0, 0.0, 1.0}, -1}, {{1.5, 0.0, 1.0}, 400}};
  sim::ScenarioEvent e;
  e.step = 200;
  e.kind = sim::ScenarioEvent::Kind::kRemove;
  e.remove_id = 3;
  s.events.push_back(e);
  return s;
}

}  // namespace

TEST(TrajectoryFigure, MarksAScheduledRemovalInDarkRedAndGoalsInAmber) {
  const auto t = tools_test::flightRun();
  plot::TrajectoryFigureOptions with;
  with.scenario = flightScenario();
  plot::TrajectoryFigureOptions without;
  const cv::Mat a = plot::renderTrajectoryFigure(t, with);
  const cv::Mat b = plot::renderTrajectoryFigure(t, without);
  EXPECT_GT(pixelsNear(a, plot::kRed, 30.0), 60) << "no removal marker";
  EXPECT_LT(pixelsNear(b, plot::kRed, 30.0), 10)
      << "without the scenario the loss is not a removal";
  const cv::Scalar amber(0, 170, 255);
  EXPECT_GT(pixelsNear(a, amber, 30.0), 100) << "no waypoint stars";
  EXPECT_LT(pixelsNear(b, amber, 30.0), 10);
}

TEST(RunVideo, NeighbourLinksFollowTheCommRadius) {
  const auto t = tools_test::flightRun();
  const auto e = metrics::swarmErrorSeries(t, 0.3);
  plot::RunVideoOptions near;
  near.comm_radius_m = 0.01;  // nobody is that close: no links
  plot::RunVideoOptions far;
  far.comm_radius_m = 5.0;
  const std::size_t frame = 120;  // step 240, formed square of 4
  cv::Mat diff;
  cv::absdiff(plot::renderRunVideoFrame(t, e, frame, near),
              plot::renderRunVideoFrame(t, e, frame, far), diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  // 4 UAVs, each linked to its 3 nearest: 6 links of ~0.4 m (~100 px in the top view).
  EXPECT_GT(cv::countNonZero(diff > 30), 400) << "links not drawn";
}

TEST(RunVideo, FrameIndexPastTheEndShowsTheLastStep) {
  const auto t = tools_test::flightRun();
  const auto e = metrics::swarmErrorSeries(t, 0.3);
  plot::RunVideoOptions opt;
  ASSERT_EQ(plot::videoFrameCount(t.size(), opt.stride), 301u);
  EXPECT_EQ(plot::videoFrameCount(801, 2), 401u);
  EXPECT_EQ(plot::videoFrameCount(1, 5), 1u);
  const cv::Mat last = plot::renderRunVideoFrame(t, e, 300, opt);
  const cv::Mat beyond = plot::renderRunVideoFrame(t, e, 5000, opt);
  EXPECT_EQ(cv::norm(last, beyond, cv::NORM_L1), 0.0);
  EXPECT_EQ(last.cols, 1280);
  EXPECT_EQ(last.rows, 720);
}

TEST(RunVideo, RejectsBadOptions) {
  const auto t = tools_test::flightRun();
  plot::RunVideoOptions opt;
  opt.stride = 0;
  EXPECT_THROW(plot::renderRunVideoFrame(t, {}, 0, opt), std::runtime_error);
  opt.stride = 1;
  opt.fourcc = "mp4";
  EXPECT_THROW(plot::renderRunVideoFrame(t, {}, 0, opt), std::runtime_error);
  EXPECT_THROW(plot::renderRunVideoFrame({}, {}, 0, plot::RunVideoOptions{}), std::runtime_error);
}

TEST(ErrorFigure, EventLinesAreDrawnWhereAsked) {
  const auto e = metrics::swarmErrorSeries(tools_test::flightRun(), 0.3);
  plot::ErrorFigureOptions with;
  with.event_steps = {200, 300};
  plot::ErrorFigureOptions without;
  const cv::Mat a = plot::renderErrorFigure({{"run", e}}, with);
  const cv::Mat b = plot::renderErrorFigure({{"run", e}}, without);
  EXPECT_GT(pixelsNear(a, plot::kBlack, 40.0), pixelsNear(b, plot::kBlack, 40.0) + 500);
}
