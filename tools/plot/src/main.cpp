// swarm_plot: the paper's figures and a run video from swarm_run / swarm_train output folders.
// Parses the command line, loads the files, calls plot/figures.hpp; every failure is one line
// on stderr and exit status 1 (CLI11 usage errors keep CLI11's own status).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sim/csv_table.hpp"
#include "metrics/formation_geometry.hpp"
#include "metrics/run_metrics.hpp"
#include "sim/scenario.hpp"
#include "metrics/trajectory.hpp"
#include "metrics/welch.hpp"
#include "plot/figures.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// tools/robustness-eval's robustness.csv: one row per (level, controller), the levels in
// file order; a level a controller lacks is NaN.
std::vector<plot::LevelSeries> readLevels(const std::string& path, const std::string& column,
                                          std::vector<std::string>* levels) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  const auto header = splitComma(line);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(path + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_level = col("level"), c_ctl = col("controller"), c_y = col(column);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::vector<plot::LevelSeries> series;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = splitComma(line);
    if (cells.size() != header.size())
      throw std::runtime_error(
          fmt::format("{}: a row has {} cells, the header {}", path, cells.size(), header.size()));
    auto lit = std::find(levels->begin(), levels->end(), cells[c_level]);
    if (lit == levels->end()) lit = levels->insert(levels->end(), cells[c_level]);
    const auto li = static_cast<std::size_t>(lit - levels->begin());
    auto sit = std::find_if(series.begin(), series.end(),
                            [&](const plot::LevelSeries& s) { return s.label == cells[c_ctl]; });
    if (sit == series.end()) sit = series.insert(series.end(), {cells[c_ctl], {}});
    sit->values.resize(std::max(sit->values.size(), li + 1), kNaN);
    std::size_t used = 0;
    try {
      sit->values[li] = std::stod(cells[c_y], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != cells[c_y].size())
      throw std::runtime_error(
          fmt::format("{}: {} '{}' is not a number", path, column, cells[c_y]));
  }
  for (auto& s : series) s.values.resize(levels->size(), kNaN);
  return series;
}

constexpr const char* kDefaultLog = "episodes.csv";  // what swarm_train writes per run

// The training log of one seed folder: DIR/<log> when --log is given, else DIR/episodes.csv,
// else its only *.csv.
std::optional<fs::path> logInDir(const fs::path& dir, const std::string& log_name) {
  if (!log_name.empty()) {
    const fs::path p = dir / log_name;
    if (fs::is_regular_file(p)) return p;
    return std::nullopt;
  }
  if (fs::is_regular_file(dir / kDefaultLog)) return dir / kDefaultLog;
  std::vector<fs::path> csvs;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".csv") csvs.push_back(e.path());
  }
  if (csvs.size() == 1) return csvs.front();
  if (csvs.size() > 1) {
    throw std::runtime_error(dir.string() + ": several *.csv files, pick the log with --log NAME");
  }
  return std::nullopt;
}

// One --runs value: comma-separated CSV files or seed folders, or one algorithm folder whose
// subfolders are the seeds.
std::vector<fs::path> seedLogs(const std::string& spec, const std::string& log_name) {
  std::vector<fs::path> logs;
  for (const auto& item : splitComma(spec)) {
    const fs::path p(item);
    if (fs::is_regular_file(p)) {
      logs.push_back(p);
      continue;
    }
    if (!fs::is_directory(p)) throw std::runtime_error(item + ": no such file or folder");
    if (auto log = logInDir(p, log_name)) {
      logs.push_back(*log);
      continue;
    }
    std::vector<fs::path> subs;
    for (const auto& e : fs::directory_iterator(p)) {
      if (e.is_directory()) subs.push_back(e.path());
    }
    std::sort(subs.begin(), subs.end());
    std::size_t found = 0;
    for (const auto& sub : subs) {
      if (auto log = logInDir(sub, log_name)) {
        logs.push_back(*log);
        ++found;
      }
    }
    if (found == 0) {
      throw std::runtime_error(
          item + ": no training log found" +
          (log_name.empty() ? std::string(" (name it with --log NAME)") : " named " + log_name));
    }
  }
  return logs;
}

struct RowFilter {
  std::string column;
  double value = 0.0;
};

RowFilter parseFilter(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::runtime_error("--where wants COLUMN=VALUE, got '" + text + "'");
  RowFilter f;
  f.column = text.substr(0, eq);
  try {
    std::size_t used = 0;
    f.value = std::stod(text.substr(eq + 1), &used);
    if (used != text.size() - eq - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw std::runtime_error("--where " + text + ": value is not a number");
  }
  return f;
}

// x and y of the rows that pass every filter. Without filters, rows with eval = 1 are dropped
// when the log has that column: swarm_train puts evaluation rows (reward 0) among the episodes.
plot::SeedCurve selectCurve(const sim::CsvTable& table, const std::string& x_col,
                            const std::string& y_col, const std::vector<RowFilter>& filters) {
  std::vector<RowFilter> use = filters;
  if (use.empty() && table.hasColumn("eval")) use.push_back({"eval", 0.0});
  const auto xi = table.columnIndex(x_col);
  const auto yi = table.columnIndex(y_col);
  std::vector<std::size_t> fi;
  for (const auto& f : use) fi.push_back(table.columnIndex(f.column));
  plot::SeedCurve c;
  for (std::size_t r = 0; r < table.rowCount(); ++r) {
    bool keep = true;
    for (std::size_t k = 0; k < use.size(); ++k) keep = keep && table.at(r, fi[k]) == use[k].value;
    if (!keep) continue;
    c.x.push_back(table.at(r, xi));
    c.y.push_back(table.at(r, yi));
  }
  if (c.x.empty())
    throw std::runtime_error(table.path() + ": no rows left after the --where filters");
  return c;
}

void checkLabels(std::vector<std::string>& labels, const std::vector<std::string>& runs,
                 const char* what) {
  if (labels.empty()) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const bool list = runs[i].find(',') != std::string::npos;
      fs::path p = fs::path(runs[i]).lexically_normal();
      if (p.filename().empty()) p = p.parent_path();  // "out/" names the folder "out"
      labels.push_back(list ? fmt::format("runs {}", i + 1) : p.filename().string());
    }
  }
  if (labels.size() != runs.size()) {
    throw std::runtime_error(
        fmt::format("{} {} given but {} --label", runs.size(), what, labels.size()));
  }
}

// --scenario: a built-in name or a YAML path; without it, RUN/scenario.yaml if present
// (metrics::findScenario, the strict reader).
std::optional<sim::Scenario> findScenario(const std::string& name_or_path,
                                          const fs::path& run_dir) {
  return metrics::findScenario(name_or_path, run_dir.string());
}

std::vector<metrics::StepError> loadErrors(const fs::path& dir, double radius_m) {
  if (fs::is_regular_file(dir / "swarm_error.csv"))
    return metrics::readSwarmErrorCsv((dir / "swarm_error.csv").string());
  if (fs::is_regular_file(dir / "trajectory.csv")) {
    return metrics::swarmErrorSeries(metrics::readTrajectoryCsv((dir / "trajectory.csv").string()),
                                     radius_m);
  }
  throw std::runtime_error(dir.string() + ": neither swarm_error.csv nor trajectory.csv");
}

fs::path trajectoryPath(const std::string& run) {
  const fs::path p(run);
  if (fs::is_regular_file(p)) return p;
  if (fs::is_regular_file(p / "trajectory.csv")) return p / "trajectory.csv";
  throw std::runtime_error(run + ": no trajectory.csv");
}

void addSize(CLI::App* cmd, plot::FigureSize& size) {
  cmd->add_option("--width", size.width_px, "image width [px]")->check(CLI::Range(400, 8000));
  cmd->add_option("--height", size.height_px, "image height [px]")->check(CLI::Range(300, 8000));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarm_plot: training curves, swarm error, trajectories (PNG) and run videos (MP4)"};
  app.require_subcommand(1);

  // training
  std::vector<std::string> train_runs, train_labels;
  std::string train_out, train_log, x_col = "env_steps", y_col = "reward_mean";
  plot::TrainingFigureOptions train_opt;
  auto* train = app.add_subcommand(
      "training", "training curves, mean +- std over seeds per algorithm (paper Fig. 2)");
  train
      ->add_option("--runs", train_runs,
                   "one per algorithm: an algorithm folder with one subfolder per seed, or seed "
                   "folders / CSV "
                   "files joined by commas")
      ->required();
  train->add_option("--label", train_labels, "legend label per --runs (default: folder name)");
  std::vector<std::string> train_where;
  train->add_option("--log", train_log,
                    "log file name inside each seed folder (default: episodes.csv, else the "
                    "folder's only *.csv)");
  train->add_option(
      "--where", train_where,
      "keep rows with COLUMN=VALUE (repeatable; default: eval=0 when the log has an eval column)");
  train->add_option("--x", x_col, "column for x")->capture_default_str();
  train->add_option("--y", y_col, "column for y")->capture_default_str();
  train
      ->add_option("--smooth", train_opt.smooth_window,
                   "moving-average window in log rows (0 = rows/50)")
      ->check(CLI::Range(0, 100000));
  train->add_option("--title", train_opt.title, "figure title");
  train->add_option("--xlabel", train_opt.xlabel, "x axis label");
  train->add_option("--ylabel", train_opt.ylabel, "y axis label");
  train->add_option("--out", train_out, "output PNG")->required();
  addSize(train, train_opt.size);

  // error
  std::vector<std::string> err_runs, err_labels;
  std::vector<int> err_events;
  std::string err_out;
  double err_radius = 0.3, err_threshold = 0.0, err_ymax = 0.0;
  plot::ErrorFigureOptions err_opt;
  auto* err = app.add_subcommand(
      "error", "swarm error E against step for several runs (paper Figs. 4, 7, 10)");
  err->add_option("--run", err_runs, "run folders (swarm_error.csv, else trajectory.csv)")
      ->required();
  err->add_option("--label", err_labels, "legend label per --run (default: folder name)");
  std::string err_scenario;
  err->add_option("--event-step", err_events,
                  "step of a topology event, drawn dashed (repeatable)");
  err->add_option("--scenario", err_scenario,
                  "scenario YAML or built-in name: its event steps when --event-step is absent "
                  "(default: FIRST_RUN/scenario.yaml if present)");
  err->add_option("--threshold", err_threshold, "draw E = this [m] dotted (e.g. 0.05); 0 = none");
  err->add_option("--ymax", err_ymax, "upper limit of E axis [m]; 0 = auto");
  err->add_option("--radius", err_radius, "R [m], only when E is computed from trajectory.csv")
      ->capture_default_str();
  err->add_option("--title", err_opt.title, "figure title");
  err->add_option("--out", err_out, "output PNG")->required();
  addSize(err, err_opt.size);

  // trajectory
  std::string traj_run, traj_out, traj_scenario;
  double traj_radius = 0.0;
  plot::TrajectoryFigureOptions traj_opt;
  auto* traj = app.add_subcommand(
      "trajectory", "top (x-y) and side (x-z) views of one run (paper Figs. 3, 5, 8)");
  traj->add_option("--run", traj_run, "run folder (or trajectory.csv)")->required();
  traj->add_option("--scenario", traj_scenario,
                   "scenario YAML or built-in name, for goals, R, shape and removal events "
                   "(default: RUN/scenario.yaml if present)");
  traj->add_option("--radius", traj_radius, "R [m] (default: the scenario's, else 0.3)");
  traj->add_flag("--full-map", traj_opt.full_map, "show the whole 6 x 6 x 3 m map");
  traj->add_option("--title", traj_opt.title, "figure title");
  traj->add_option("--out", traj_out, "output PNG")->required();
  addSize(traj, traj_opt.size);

  // video
  std::string vid_run, vid_out, vid_scenario;
  double vid_radius = 0.0;
  plot::RunVideoOptions vid_opt;
  auto* vid = app.add_subcommand(
      "video", "MP4 of one run: top and side views, ids, slots, neighbour links, E");
  vid->add_option("--run", vid_run, "run folder (trajectory.csv, swarm_error.csv optional)")
      ->required();
  vid->add_option("--scenario", vid_scenario,
                  "scenario YAML or built-in name (default: RUN/scenario.yaml if present)");
  vid->add_option("--radius", vid_radius, "R [m] (default: the scenario's, else 0.3)");
  vid->add_option("--comm-radius", vid_opt.comm_radius_m, "neighbour link distance d_c [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  vid->add_option("--neighbours", vid_opt.max_neighbours,
                  "links to the K nearest within d_c (0 = all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  vid->add_option("--stride", vid_opt.stride, "steps per video frame")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  vid->add_option("--fps", vid_opt.fps, "frames per second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 240.0));
  vid->add_option("--width", vid_opt.width_px, "frame width [px]")
      ->capture_default_str()
      ->check(CLI::Range(320, 3840));
  vid->add_option("--height", vid_opt.height_px, "frame height [px]")
      ->capture_default_str()
      ->check(CLI::Range(240, 2160));
  vid->add_option("--fourcc", vid_opt.fourcc, "codec fourcc")->capture_default_str();
  int vid_frame = -1;
  vid->add_option("--frame", vid_frame,
                  "with --out F.png: write this one frame as a still (default: the last)")
      ->check(CLI::NonNegativeNumber);
  vid->add_option("--out", vid_out, "output MP4 (or a .png for one still frame)")->required();

  // levels
  std::string lv_csv, lv_y = "slot_error_p95_m", lv_out, lv_title;
  auto* lv = app.add_subcommand(
      "levels", "a metric against named levels, one line per controller (tools/robustness-eval)");
  lv->add_option("--csv", lv_csv, "CSV with columns level, controller and the metric")->required();
  lv->add_option("--y", lv_y, "the metric's column")->capture_default_str();
  lv->add_option("--title", lv_title, "figure title");
  lv->add_option("--out", lv_out, "output PNG")->required();

  // welch
  std::string welch_a, welch_b, welch_log, welch_y = "reward_mean", welch_out;
  std::vector<std::string> welch_runs, welch_labels, welch_where;
  double welch_tail = 0.1;
  auto* welch = app.add_subcommand(
      "welch",
      "Welch's t-test (JSON) on two samples, or on two algorithms' converged training values");
  welch->add_option("--a", welch_a, "sample A: comma-separated numbers");
  welch->add_option("--b", welch_b, "sample B: comma-separated numbers");
  welch->add_option(
      "--runs", welch_runs,
      "two training run specs, as for `training --runs`; one value per seed: the mean of "
      "the last --tail of its log rows");
  welch->add_option("--label", welch_labels, "labels for the two --runs");
  welch->add_option("--log", welch_log,
                    "log file name inside each seed folder (default: episodes.csv)");
  welch->add_option("--where", welch_where,
                    "keep rows with COLUMN=VALUE (default: eval=0 when present)");
  welch->add_option("--y", welch_y, "column whose converged value is compared")
      ->capture_default_str();
  welch->add_option("--tail", welch_tail, "fraction of the last log rows averaged per seed")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  welch->add_option("--out", welch_out, "also write the JSON here");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*train) {
      checkLabels(train_labels, train_runs, "--runs");
      std::vector<RowFilter> filters;
      for (const auto& w : train_where) filters.push_back(parseFilter(w));
      std::vector<plot::AlgorithmCurves> algos;
      for (std::size_t i = 0; i < train_runs.size(); ++i) {
        plot::AlgorithmCurves a;
        a.label = train_labels[i];
        for (const auto& log : seedLogs(train_runs[i], train_log)) {
          const auto table = sim::CsvTable::read(log.string());
          a.seeds.push_back(selectCurve(table, x_col, y_col, filters));
        }
        algos.push_back(std::move(a));
      }
      if (train_opt.xlabel == plot::TrainingFigureOptions{}.xlabel && x_col != "env_steps")
        train_opt.xlabel = x_col;
      if (train_opt.ylabel == plot::TrainingFigureOptions{}.ylabel && y_col != "reward_mean")
        train_opt.ylabel = y_col;
      plot::writePng(train_out, plot::renderTrainingFigure(algos, train_opt));
    } else if (*lv) {
      std::vector<std::string> levels;
      const auto series = readLevels(lv_csv, lv_y, &levels);
      plot::LevelsFigureOptions o;
      if (!lv_title.empty()) o.title = lv_title;
      o.ylabel = lv_y;
      plot::writePng(lv_out, plot::renderLevelsFigure(levels, series, o));
    } else if (*welch) {
      std::vector<double> a, b;
      std::string label_a = "a", label_b = "b";
      auto numbers = [](const std::string& text, const char* what) {
        std::vector<double> v;
        for (const auto& item : splitComma(text)) {
          std::size_t used = 0;
          double x = 0.0;
          try {
            x = std::stod(item, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used != item.size())
            throw std::runtime_error(fmt::format("{}: '{}' is not a number", what, item));
          v.push_back(x);
        }
        return v;
      };
      if (!welch_runs.empty()) {
        if (!welch_a.empty() || !welch_b.empty())
          throw std::runtime_error("give --runs or --a/--b, not both");
        if (welch_runs.size() != 2) throw std::runtime_error("welch compares exactly two --runs");
        checkLabels(welch_labels, welch_runs, "--runs");
        std::vector<RowFilter> filters;
        for (const auto& w : welch_where) filters.push_back(parseFilter(w));
        std::vector<double>* out[2] = {&a, &b};
        for (std::size_t i = 0; i < 2; ++i) {
          for (const auto& log : seedLogs(welch_runs[i], welch_log)) {
            const auto table = sim::CsvTable::read(log.string());
            const auto curve = selectCurve(table, welch_y, welch_y, filters);
            out[i]->push_back(metrics::tailMean(curve.y, welch_tail));
          }
        }
        label_a = welch_labels[0];
        label_b = welch_labels[1];
      } else {
        if (welch_a.empty() || welch_b.empty())
          throw std::runtime_error("welch needs --a and --b, or two --runs");
        a = numbers(welch_a, "--a");
        b = numbers(welch_b, "--b");
      }
      const auto r = metrics::welchTTest(a, b);
      nlohmann::json j;
      j["a"] = {{"label", label_a}, {"values", a}, {"mean", r.mean_a}, {"var", r.var_a}};
      j["b"] = {{"label", label_b}, {"values", b}, {"mean", r.mean_b}, {"var", r.var_b}};
      j["t"] = r.t;
      j["dof"] = r.dof;
      j["p_two_sided"] = r.p_two_sided;
      if (!welch_runs.empty()) {
        j["column"] = welch_y;
        j["tail"] = welch_tail;
      }
      std::cout << j.dump(2) << '\n';
      if (!welch_out.empty()) {
        std::ofstream f(welch_out);
        f << j.dump(2) << '\n';
        if (!f) throw std::runtime_error(welch_out + ": cannot write");
      }
    } else if (*err) {
      checkLabels(err_labels, err_runs, "--run");
      std::vector<plot::ErrorSeries> runs;
      for (std::size_t i = 0; i < err_runs.size(); ++i) {
        runs.push_back({err_labels[i], loadErrors(err_runs[i], err_radius)});
      }
      err_opt.event_steps = err_events;
      if (err_events.empty()) {
        const fs::path first(err_runs.front());
        if (const auto sc =
                findScenario(err_scenario, fs::is_directory(first) ? first : first.parent_path())) {
          err_opt.event_steps = metrics::eventSteps(*sc);
        }
      }
      if (err_threshold > 0.0) err_opt.threshold_m = err_threshold;
      if (err_ymax > 0.0) err_opt.y_max_m = err_ymax;
      plot::writePng(err_out, plot::renderErrorFigure(runs, err_opt));
    } else if (*traj) {
      const fs::path path = trajectoryPath(traj_run);
      traj_opt.scenario = findScenario(traj_scenario, path.parent_path());
      traj_opt.radius_m =
          traj_radius > 0.0 ? traj_radius : (traj_opt.scenario ? traj_opt.scenario->radius_m : 0.3);
      traj_opt.slot_geometry = metrics::coreSlotGeometry(
          traj_opt.scenario ? traj_opt.scenario->formation() : flight::FormationSpec{});
      plot::writePng(traj_out, plot::renderTrajectoryFigure(
                                   metrics::readTrajectoryCsv(path.string()), traj_opt));
    } else if (*vid) {
      const fs::path path = trajectoryPath(vid_run);
      vid_opt.scenario = findScenario(vid_scenario, path.parent_path());
      vid_opt.radius_m =
          vid_radius > 0.0 ? vid_radius : (vid_opt.scenario ? vid_opt.scenario->radius_m : 0.3);
      vid_opt.slot_geometry = metrics::coreSlotGeometry(
          vid_opt.scenario ? vid_opt.scenario->shape : flight::FormationShape::kPolygon);
      const auto trajectory = metrics::readTrajectoryCsv(path.string());
      const fs::path err_csv = path.parent_path() / "swarm_error.csv";
      const auto errors = fs::is_regular_file(err_csv)
                              ? metrics::readSwarmErrorCsv(err_csv.string())
                              : metrics::swarmErrorSeries(trajectory, vid_opt.radius_m);
      if (fs::path(vid_out).extension() == ".png") {
        const std::size_t last = plot::videoFrameCount(trajectory.size(), vid_opt.stride) - 1;
        const std::size_t k =
            vid_frame < 0 ? last : std::min(last, static_cast<std::size_t>(vid_frame));
        plot::writePng(vid_out, plot::renderRunVideoFrame(trajectory, errors, k, vid_opt));
      } else {
        const int frames = plot::writeRunVideo(trajectory, errors, vid_out, vid_opt);
        std::cout << fmt::format("{}: {} frames at {} fps\n", vid_out, frames, vid_opt.fps);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "swarm_plot: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
