// qw_tool: host side of the Cortex-M4 example firmware.
//   qw_tool gen --variant gat|mlp --hidden H [--history N] [--activation relu|tanh]
//               [--seed S] [--flip-byte OFFSET] --out FILE.qw
//       A synthetic int8 actor (2 x H hidden) written with the core's own writer and
//       deterministic pseudo-random weights: a stand-in of the right size and layout until
//       the trainer's file exists (flight/firmware embeds it; SWARM_FIRMWARE_WEIGHTS swaps
//       in a real one). --flip-byte inverts one byte after sealing: a corrupt file for the
//       firmware's refuse-to-fly test. --history N (default 0) gives the actor an input of
//       the last N actions, --activation (default relu) its hidden layers' activation
//       (L2F's actor: --history 32 --activation tanh).
//   qw_tool check --qw FILE.qw --log FW.log [--tol T] [--max-stack BYTES]
//       Replays firmware::DemoScenario through the same extern "C" facade on the host and
//       compares every STEP (actor) and PID (PID mode) line of the firmware's semihosting
//       log: rc, flags, neighbour count equal, |u_host - u_fw| <= T (default kGoldenTolerance).
//       With --max-stack, the firmware's measured stack high-water mark (STACK line) must not
//       exceed it. Prints the max |du| and, from the BENCH line, instructions per step and per
//       inference.
//   qw_tool expect --qw FILE.qw
//       Prints the STEP lines the firmware must produce (debugging aid).
// Exit status: 0 ok, 1 mismatch or bad input (one-line reason on stderr).
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/demo_scenario.hpp"
#include "flight/core/flight_c_api.h"
#include "flight/core/weight_file.hpp"

namespace {

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "qw_tool: %s\n", why.c_str());
  std::exit(1);
}

std::map<std::string, std::string> parseArgs(int argc, char** argv, int first) {
  std::map<std::string, std::string> a;
  for (int i = first; i < argc; ++i) {
    const std::string k = argv[i];
    if (k.rfind("--", 0) != 0 || i + 1 >= argc)
      die("bad argument '" + k + "' (see the header of qw_tool.cpp)");
    a[k.substr(2)] = argv[++i];
  }
  return a;
}

std::string need(const std::map<std::string, std::string>& a, const std::string& k) {
  const auto it = a.find(k);
  if (it == a.end()) die("missing --" + k);
  return it->second;
}

unsigned long toUnsigned(const std::string& s, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const unsigned long v = std::strtoul(s.c_str(), &end, 0);
  if (errno != 0 || end == s.c_str() || *end != '\0') die(what + " is not a number: '" + s + "'");
  return v;
}

std::vector<uint8_t> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) die("cannot open " + path);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// splitmix64: deterministic on every platform (std distributions are not specified
// bit-for-bit across standard libraries).
struct SplitMix {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform(float a) {  // [-a, a)
    return a * (static_cast<float>(next() >> 40) * (2.0f / 16777216.0f) - 1.0f);
  }
};

int cmdGen(const std::map<std::string, std::string>& a) {
  const std::string variant = need(a, "variant");
  const uint32_t hidden = static_cast<uint32_t>(toUnsigned(need(a, "hidden"), "--hidden"));
  const uint64_t seed = a.count("seed") ? toUnsigned(a.at("seed"), "--seed") : 1u;
  const std::string out = need(a, "out");
  flight::WeightFileSource src;
  src.desc.hidden1 = hidden;
  src.desc.hidden2 = hidden;
  if (variant == "mlp") {
    src.desc.variant = flight::ActorVariant::kMlp;
    src.desc.neighbour_dim = flight::kNeighbourDim;
    src.desc.key_dim = 0;
    src.desc.attn_dim = 0;
  } else if (variant != "gat") {
    die("--variant must be gat or mlp");
  }
  src.desc.action_history =
      a.count("history") ? static_cast<uint32_t>(toUnsigned(a.at("history"), "--history")) : 0u;
  const std::string act = a.count("activation") ? a.at("activation") : "relu";
  if (act == "tanh") {
    src.desc.hidden_activation = flight::HiddenActivation::kTanh;
  } else if (act != "relu") {
    die("--activation must be relu or tanh");
  }
  if (src.desc.action_history > static_cast<uint32_t>(flight::kMaxActionHistory)) {
    die("--history above flight::kMaxActionHistory (" + std::to_string(flight::kMaxActionHistory) +
        ")");
  }
  if (flight::validateDescriptor(src.desc) != flight::Status::kOk) die("hidden width out of range");
  // Xavier-uniform matrices, small biases: the value ranges of a freshly initialised actor,
  // so the int8 scales and activations look like a real file's.
  SplitMix rng{seed};
  std::vector<std::vector<float>> store(flight::kTensorCount);
  for (int i = 0; i < flight::kTensorCount; ++i) {
    const flight::TensorShape s = flight::tensorShape(src.desc, static_cast<flight::TensorId>(i));
    store[i].resize(static_cast<size_t>(s.size()));
    const float amp = s.is_bias ? 0.1f : std::sqrt(6.0f / static_cast<float>(s.rows + s.cols));
    for (float& x : store[i]) x = rng.uniform(amp);
    src.tensors.t[i] = store[i].empty() ? nullptr : store[i].data();
  }
  src.norm = flight::identityNormalisation();
  for (int ax = 0; ax < 3; ++ax) {  // flight ranges to about unit scale
    src.norm.self_scale[flight::kObsVelocity + ax] = 1.0f / 0.8f;
    src.norm.self_scale[flight::kObsOmega + ax] = 1.0f / 2.0f;
    src.norm.self_scale[flight::kObsGoal + ax] = 1.0f / 0.5f;
    src.norm.neighbour_scale[ax] = 1.0f / 0.5f;
    src.norm.neighbour_scale[3 + ax] = 1.0f / 0.8f;
  }
  src.norm.self_offset[flight::kObsPosition + 2] = 1.0f;
  src.provenance.seed = seed;
  const std::string algo = "SYNTHETIC-" + variant;
  std::memcpy(src.provenance.algo.data(), algo.c_str(), algo.size() + 1);
  size_t size = 0;
  (void)flight::writeWeightFile(src, nullptr, 0, &size);
  std::vector<uint8_t> buf(size);
  const flight::Status st = flight::writeWeightFile(src, buf.data(), buf.size(), &size);
  if (st != flight::Status::kOk) die(std::string("writer: ") + flight::statusMessage(st));
  if (a.count("flip-byte")) {
    const unsigned long off = toUnsigned(a.at("flip-byte"), "--flip-byte");
    if (off >= size) die("--flip-byte beyond the file");
    buf[off] = static_cast<uint8_t>(~buf[off]);
  }
  std::ofstream f(out, std::ios::binary);
  f.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(size));
  if (!f) die("cannot write " + out);
  return 0;
}

struct StepLine {
  int rc = 0;
  uint32_t flags = 0;
  int n = 0;
  float u[4] = {0, 0, 0, 0};
};

float fromBits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// The host's answer for the demo run, through the facade the firmware calls.
// use_pid: the firmware's second pass (PID mode, no weights).
std::vector<StepLine> replay(const std::vector<uint8_t>& qw, bool use_pid) {
  swarm_flight_config_t config;
  swarm_flight_default_config(&config);
  config.uav_id = firmware::kDemoUavId;
  config.use_pid = use_pid ? 1 : 0;
  const int rc = use_pid ? swarm_flight_init(&config, nullptr, 0)
                         : swarm_flight_init(&config, qw.data(), qw.size());
  if (rc != SWARM_FLIGHT_OK) die(std::string("host init: ") + swarm_flight_status_message(rc));
  firmware::DemoScenario scenario;
  firmware::DemoStep s{};
  std::vector<StepLine> out;
  for (uint32_t k = 0; k < firmware::kDemoSteps; ++k) {
    scenario.next(k, &s);
    for (int j = 0; j < s.neighbour_count; ++j)
      (void)swarm_flight_update_neighbour(&s.neighbours[j], k);
    if (s.new_slot) (void)swarm_flight_set_slot(s.slot_pos_m, 0.0f);
    swarm_flight_output_t o;
    StepLine l;
    l.rc = swarm_flight_step(&s.self, k, &o);
    l.flags = o.flags;
    l.n = o.neighbour_count;
    for (int i = 0; i < 4; ++i) l.u[i] = o.u[i];
    out.push_back(l);
  }
  return out;
}

int cmdExpect(const std::map<std::string, std::string>& a) {
  const std::vector<StepLine> ref = replay(readFile(need(a, "qw")), false);
  for (size_t k = 0; k < ref.size(); ++k) {
    std::printf("STEP %zu rc=%d flags=%08x n=%d", k, ref[k].rc, ref[k].flags, ref[k].n);
    for (float u : ref[k].u) {
      uint32_t b;
      std::memcpy(&b, &u, sizeof b);
      std::printf(" %08x", b);
    }
    std::printf("\n");
  }
  return 0;
}

// key=value fields of one log line.
std::map<std::string, std::string> fields(const std::string& line) {
  std::map<std::string, std::string> f;
  std::istringstream in(line);
  std::string tok;
  while (in >> tok) {
    const size_t eq = tok.find('=');
    if (eq != std::string::npos) f[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return f;
}

int cmdCheck(const std::map<std::string, std::string>& a) {
  const std::vector<uint8_t> qw = readFile(need(a, "qw"));
  const double tol = a.count("tol") ? std::strtod(a.at("tol").c_str(), nullptr)
                                    : static_cast<double>(flight::kGoldenTolerance);
  std::ifstream log(need(a, "log"));
  if (!log) die("cannot open " + a.at("log"));
  // Actor run ("STEP" lines) and PID run ("PID" lines), each against its host replay.
  std::map<std::string, std::vector<StepLine>> refs{{"STEP", replay(qw, false)},
                                                    {"PID", replay(qw, true)}};
  std::map<std::string, std::vector<bool>> seen;
  std::map<std::string, double> max_du;
  std::map<std::string, int> exact;
  for (const auto& r : refs) seen[r.first].assign(r.second.size(), false);
  bool init_ok = false, self_ok = false, pid_init_ok = false, done = false;
  std::map<std::string, std::string> bench, stack;
  int bad = 0;
  std::string line;
  while (std::getline(log, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "INIT") init_ok = fields(line)["rc"] == "0";
    if (tag == "SELFTEST") self_ok = fields(line)["rc"] == "0";
    if (tag == "PIDINIT") pid_init_ok = fields(line)["rc"] == "0";
    if (tag == "DONE") done = true;
    if (tag == "BENCH") bench = fields(line);
    if (tag == "STACK") stack = fields(line);
    if (tag == "FAULT") die("firmware faulted");
    if (refs.count(tag) == 0) continue;
    const std::vector<StepLine>& ref = refs[tag];
    size_t k = 0;
    in >> k;
    auto f = fields(line);
    std::vector<std::string> toks;
    std::string t;
    while (in >> t) toks.push_back(t);
    if (k >= ref.size() || toks.size() != 7) die("malformed line: " + line);
    StepLine got;
    got.rc = std::atoi(f["rc"].c_str());
    got.flags = static_cast<uint32_t>(std::strtoul(f["flags"].c_str(), nullptr, 16));
    got.n = std::atoi(f["n"].c_str());
    for (int i = 0; i < 4; ++i)
      got.u[i] = fromBits(static_cast<uint32_t>(std::strtoul(toks[3 + i].c_str(), nullptr, 16)));
    const StepLine& r = ref[k];
    seen[tag][k] = true;
    bool ok = got.rc == r.rc && got.flags == r.flags && got.n == r.n;
    bool same_bits = ok;
    for (int i = 0; i < 4; ++i) {
      const double du = std::fabs(static_cast<double>(got.u[i]) - static_cast<double>(r.u[i]));
      if (!(du <= tol)) ok = false;  // NaN fails too
      if (du > max_du[tag]) max_du[tag] = du;
      if (std::memcmp(&got.u[i], &r.u[i], sizeof(float)) != 0) same_bits = false;
    }
    exact[tag] += same_bits ? 1 : 0;
    if (!ok) {
      ++bad;
      std::fprintf(stderr,
                   "%s %zu: firmware rc=%d flags=%08x n=%d u=(%g %g %g %g), host rc=%d flags=%08x "
                   "n=%d u=(%g %g %g %g)\n",
                   tag.c_str(), k, got.rc, got.flags, got.n, static_cast<double>(got.u[0]),
                   static_cast<double>(got.u[1]), static_cast<double>(got.u[2]),
                   static_cast<double>(got.u[3]), r.rc, r.flags, r.n, static_cast<double>(r.u[0]),
                   static_cast<double>(r.u[1]), static_cast<double>(r.u[2]),
                   static_cast<double>(r.u[3]));
    }
  }
  if (!init_ok) die("firmware INIT did not report rc=0");
  if (!self_ok) die("firmware SELFTEST did not report rc=0");
  if (!pid_init_ok) die("firmware PIDINIT did not report rc=0");
  for (const auto& sv : seen) {
    for (size_t k = 0; k < sv.second.size(); ++k) {
      if (!sv.second[k]) die("firmware log lacks " + sv.first + " " + std::to_string(k));
    }
  }
  if (!done) die("firmware did not reach DONE");
  if (a.count("max-stack")) {
    const unsigned long limit = toUnsigned(a.at("max-stack"), "--max-stack");
    if (stack.count("used_bytes") == 0) die("firmware log has no STACK line");
    const unsigned long used = toUnsigned(stack["used_bytes"], "STACK used_bytes");
    if (used > limit) {
      die("stack high-water mark " + std::to_string(used) + " B exceeds --max-stack " +
          std::to_string(limit) + " B");
    }
    std::printf("stack_used=%lu max_stack=%lu\n", used, limit);
  }
  std::printf(
      "steps=%zu bit_identical=%d max_abs_du=%.3g pid_bit_identical=%d pid_max_abs_du=%.3g "
      "tol=%.3g mismatches=%d\n",
      refs["STEP"].size(), exact["STEP"], max_du["STEP"], exact["PID"], max_du["PID"], tol, bad);
  if (!bench.empty()) {
    // ticks -> instructions with the in-run calibration (only meaningful under -icount).
    const double ci = std::strtod(bench["calib_insns"].c_str(), nullptr);
    const double ct = std::strtod(bench["calib_ticks"].c_str(), nullptr);
    if (ct > 0.0) {
      const double ipt = ci / ct;
      const double steps = std::strtod(bench["steps"].c_str(), nullptr);
      const double inf = std::strtod(bench["inferences"].c_str(), nullptr);
      std::printf(
          "insns_per_tick=%.2f insns_per_step=%.0f insns_per_inference=%.0f insns_init=%.0f "
          "insns_per_pid_step=%.0f\n",
          ipt, ipt * std::strtod(bench["step_ticks"].c_str(), nullptr) / steps,
          ipt * std::strtod(bench["actor_ticks"].c_str(), nullptr) / inf,
          ipt * std::strtod(bench["init_ticks"].c_str(), nullptr),
          ipt * std::strtod(bench["pid_step_ticks"].c_str(), nullptr) / steps);
    }
  }
  return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "gen") return cmdGen(parseArgs(argc, argv, 2));
  if (cmd == "check") return cmdCheck(parseArgs(argc, argv, 2));
  if (cmd == "expect") return cmdExpect(parseArgs(argc, argv, 2));
  std::fprintf(stderr, "usage: qw_tool gen|check|expect ... (see the header of qw_tool.cpp)\n");
  return cmd == "--help" || cmd == "-h" ? 0 : 1;
}
