// swarm_plot end to end on synthetic run folders: every subcommand writes a file that decodes
// and shows data (not a blank canvas); bad input fails with one line and a non-zero exit.
// SWARM_PLOT_TEST_KEEP=DIR keeps the inputs and outputs in DIR for looking at them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "metrics/run_metrics.hpp"
#include "metrics/trajectory.hpp"
#include "plot/axes.hpp"
#include "synthetic_run.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class SwarmPlot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* keep = std::getenv("SWARM_PLOT_TEST_KEEP");
    dir_ = keep ? fs::path(keep)
                : fs::temp_directory_path() / ("swarm_plot_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    makeRun(dir_ / "gat", 0.0);
    makeRun(dir_ / "pid", 0.04);
    makeTraining();
  }
  static void TearDownTestSuite() {
    if (!std::getenv("SWARM_PLOT_TEST_KEEP")) fs::remove_all(dir_);
  }

  // The flight of synthetic_run.hpp, optionally with a slow wobble on every UAV (a worse
  // controller), plus its swarm_error.csv and scenario.yaml.
  static void makeRun(const fs::path& run, double wobble_m) {
    fs::create_directories(run);
    auto t = tools_test::flightRun();
    for (auto& f : t) {
      for (auto& u : f.uavs) u.pos_m.x += wobble_m * std::sin(0.05 * f.step + u.id);
    }
    metrics::writeTrajectoryCsv((run / "trajectory.csv").string(), t);
    metrics::writeSwarmErrorCsv((run / "swarm_error.csv").string(),
                                metrics::swarmErrorSeries(t, 0.3));
    std::ofstream(run / "scenario.yaml")
        << "name: synthetic\nuavs: 5\nshape: polygon\nradius: 0.3\nsteps: 600\n"
           "waypoints:\n  - {pos: [0.0, 0.0, 1.0]}\n  - {pos: [1.5, 0.0, 1.0], at_step: 400}\n"
           "events:\n  - {step: 200, remove: 3}\n  - {step: 300, add: [-1.0, 1.0, 1.0]}\n";
  }

  // Two algorithms x 3 seeds of an episode log; the better one has a higher plateau.
  static void makeTraining() {
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 4.0);
    for (const auto& [algo, plateau] :
         {std::pair<std::string, double>{"per-maddpg-gat", -5.0}, {"maddpg", -20.0}}) {
      for (int seed = 0; seed < 3; ++seed) {
        const fs::path d = dir_ / "train" / algo / ("seed" + std::to_string(seed));
        fs::create_directories(d);
        // swarm_train's layout: episodes.csv with an evaluation row (eval = 1, reward 0) every
        // 50 episodes, and eval.csv beside it.
        std::ofstream log(d / "episodes.csv");
        std::ofstream(d / "eval.csv") << "env_steps,swarm_error\n0,0.3\n";
        log << "episode,env_steps,wall_s,reward_mean,swarm_error,slot_error,crashes,length,eval\n";
        for (int ep = 0; ep < 400 - 20 * seed; ++ep) {
          const double x = ep * 500.0;
          const double r = plateau - 60.0 * std::exp(-x / (30000.0 + 10000.0 * seed)) + noise(rng);
          const double e = 0.3 * std::exp(-x / (20000.0 - 500.0 * plateau));
          log << ep << ',' << x << ',' << ep * 0.5 << ',' << r << ',' << e << ",0,0,500,0\n";
          if (ep % 50 == 0)
            log << ep << ',' << x + 250.0 << ',' << ep * 0.5 << ",0.0," << e << ",0,0,500,1\n";
        }
      }
    }
  }

  static Result run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd =
        std::string(SWARM_PLOT_BIN) + " " + args + " > " + out.string() + " 2> " + err.string();
    const int status = std::system(cmd.c_str());
    Result r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readAll(out);
    r.err = readAll(err);
    return r;
  }

  // Pixels that are not (near) white, and pixels close to a given colour.
  static int inkPixels(const cv::Mat& img) {
    cv::Mat gray;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(gray < 225);
  }
  static int colourPixels(const cv::Mat& img, const cv::Scalar& bgr, double tol = 40.0) {
    cv::Mat mask;
    cv::inRange(img, bgr - cv::Scalar(tol, tol, tol), bgr + cv::Scalar(tol, tol, tol), mask);
    return cv::countNonZero(mask);
  }
  static void expectPlot(const fs::path& png, int width, int height) {
    const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << png << " does not decode";
    EXPECT_EQ(img.cols, width);
    EXPECT_EQ(img.rows, height);
    const int total = img.cols * img.rows;
    EXPECT_GT(inkPixels(img), total / 100) << "almost blank";
    EXPECT_LT(inkPixels(img), total / 2) << "mostly ink: background not drawn?";
    // The first data series is drawn in the first palette colour, the second in the second.
    EXPECT_GT(colourPixels(img, plot::paletteColour(0)), 300) << "no first series";
    EXPECT_GT(colourPixels(img, plot::paletteColour(1)), 300) << "no second series";
  }

  static fs::path dir_;
};

fs::path SwarmPlot::dir_;

}  // namespace

TEST_F(SwarmPlot, HelpListsTheSubcommands) {
  const auto r = run("--help");
  EXPECT_EQ(r.rc, 0);
  for (const char* sub : {"training", "error", "trajectory", "video"}) {
    EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  }
}

TEST_F(SwarmPlot, TrainingCurvesPng) {
  const fs::path out = dir_ / "training.png";
  const auto r = run("training --runs " + (dir_ / "train/per-maddpg-gat").string() + " --runs " +
                     (dir_ / "train/maddpg").string() +
                     " --label PER-MADDPG-GAT --label MADDPG --out " + out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  expectPlot(out, 1400, 850);
}

TEST_F(SwarmPlot, TrainingCurvesFromCommaSeparatedFilesAndAnotherColumn) {
  const fs::path out = dir_ / "training_error.png";
  const auto a = dir_ / "train/maddpg";
  const auto r =
      run("training --runs " + (a / "seed0/episodes.csv").string() + "," + (a / "seed1").string() +
          " --runs " + (dir_ / "train/per-maddpg-gat/seed2").string() +
          " --x episode --y swarm_error --width 900 --height 600 --out " + out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  expectPlot(out, 900, 600);
}

TEST_F(SwarmPlot, SwarmErrorPngWithEventLines) {
  const fs::path out = dir_ / "swarm_error.png";
  const auto r =
      run("error --run " + (dir_ / "gat").string() + " --run " + (dir_ / "pid").string() +
          " --label GAT --label PID --event-step 200 --event-step 300 --threshold 0.05 --out " +
          out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  expectPlot(out, 1400, 850);
}

TEST_F(SwarmPlot, TrajectoryPngTopAndSideView) {
  const fs::path out = dir_ / "trajectory.png";
  const auto r = run("trajectory --run " + (dir_ / "gat").string() + " --title synthetic --out " +
                     out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  expectPlot(out, 1600, 820);
}

TEST_F(SwarmPlot, VideoDecodesWithOneFramePerStrideAndMotion) {
  const fs::path out = dir_ / "run.mp4";
  const auto r =
      run("video --run " + (dir_ / "gat").string() + " --stride 4 --out " + out.string());
  ASSERT_EQ(r.rc, 0) << r.err;
  cv::VideoCapture cap(out.string());
  ASSERT_TRUE(cap.isOpened()) << "mp4 does not open";
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_WIDTH), 1280);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_HEIGHT), 720);
  cv::Mat frame, first, last;
  int frames = 0;
  while (cap.read(frame)) {
    if (frames == 0) first = frame.clone();
    last = frame.clone();
    ++frames;
  }
  EXPECT_EQ(frames, 151) << "rows 0..599 at stride 4: 0, 4, ..., 596 and the last row 599";
  ASSERT_FALSE(first.empty());
  EXPECT_GT(inkPixels(first), first.cols * first.rows / 100) << "blank frame";
  EXPECT_GT(colourPixels(first, plot::paletteColour(0), 50.0), 40) << "UAV 0 not drawn";
  cv::Mat diff;
  cv::absdiff(first, last, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(diff > 40), 2000) << "first and last frames look the same";
}

TEST_F(SwarmPlot, MissingRunFolderFailsWithOneLine) {
  const auto r =
      run("trajectory --run " + (dir_ / "nope").string() + " --out " + (dir_ / "x.png").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(r.err.rfind("swarm_plot: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(SwarmPlot, EvaluationRowsAreLeftOutOfTrainingCurves) {
  // The eval = 1 rows carry reward 0: kept (--where length=500 keeps every row) they change
  // the curve; by default they are dropped exactly as with --where eval=0.
  const fs::path kept = dir_ / "training_eval_kept.png",
                 dropped = dir_ / "training_eval_dropped.png",
                 deflt = dir_ / "training_eval_default.png";
  const std::string base = "training --runs " + (dir_ / "train/maddpg").string();
  ASSERT_EQ(run(base + " --where eval=0 --out " + dropped.string()).rc, 0);
  ASSERT_EQ(run(base + " --where length=500 --out " + kept.string()).rc, 0);
  ASSERT_EQ(run(base + " --out " + deflt.string()).rc, 0);
  const cv::Mat a = cv::imread(dropped.string()), b = cv::imread(kept.string()),
                c = cv::imread(deflt.string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  ASSERT_FALSE(c.empty());
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0.0) << "the filter made no difference";
  EXPECT_EQ(cv::norm(a, c, cv::NORM_L1), 0.0) << "default is not eval=0";
  EXPECT_EQ(run(base + " --where eval --out " + dropped.string()).rc, 1);
  EXPECT_EQ(run(base + " --where eval=2 --out " + dropped.string()).rc, 1) << "no rows left";
}

TEST_F(SwarmPlot, WelchOnValuesPrintsTheReferenceResult) {
  const auto r = run("welch --a 1,2,3,4,5 --b 2,4,6,8,10");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["t"].get<double>(), -1.8973665961, 1e-9);
  EXPECT_NEAR(j["p_two_sided"].get<double>(), 0.107531194931, 1e-9);
}

TEST_F(SwarmPlot, WelchOnTrainingRunsComparesConvergedRewardsPerSeed) {
  const auto r = run("welch --runs " + (dir_ / "train/per-maddpg-gat").string() + " --runs " +
                     (dir_ / "train/maddpg").string() + " --tail 0.2");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["a"]["values"].size(), 3u) << "one converged value per seed";
  EXPECT_EQ(j["a"]["label"], "per-maddpg-gat");
  // Plateaus -5 and -20 (minus a decaying term): A is clearly better.
  EXPECT_GT(j["a"]["mean"].get<double>(), j["b"]["mean"].get<double>() + 5.0);
  EXPECT_LT(j["p_two_sided"].get<double>(), 0.05);
}

TEST_F(SwarmPlot, WelchRejectsBadNumbersAndTooFewValues) {
  EXPECT_EQ(run("welch --a 1,x --b 1,2").rc, 1);
  EXPECT_EQ(run("welch --a 1 --b 1,2").rc, 1);
  EXPECT_EQ(run("welch --a 1,2").rc, 1);
  EXPECT_EQ(run("welch --runs " + (dir_ / "train/maddpg").string()).rc, 1) << "needs two";
}

TEST_F(SwarmPlot, UnknownColumnIsNamed) {
  const auto r = run("training --runs " + (dir_ / "train/maddpg").string() + " --y no_such --out " +
                     (dir_ / "x.png").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no_such"), std::string::npos) << r.err;
}

TEST_F(SwarmPlot, LabelCountMustMatchRuns) {
  const auto r =
      run("error --run " + (dir_ / "gat").string() + " --run " + (dir_ / "pid").string() +
          " --label only-one --out " + (dir_ / "x.png").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--label"), std::string::npos) << r.err;
}

TEST_F(SwarmPlot, UnwritableOutputFails) {
  EXPECT_EQ(run("error --run " + (dir_ / "gat").string() + " --out /nonexistent/dir/x.png").rc, 1);
  EXPECT_EQ(run("video --run " + (dir_ / "gat").string() + " --out /nonexistent/dir/x.mp4").rc, 1);
}

TEST_F(SwarmPlot, MissingSubcommandOrRequiredOptionIsAUsageError) {
  EXPECT_NE(run("").rc, 0);
  EXPECT_NE(run("error").rc, 0);
}
