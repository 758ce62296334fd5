#include <trainer/actor_init.hpp>

#include <cstring>
#include <stdexcept>
#include <vector>

namespace trainer {
namespace {

constexpr std::uint32_t kActorParamsMagic = 0x50544341;  // "ACTP"
constexpr std::uint32_t kActorParamsVersion = 1;

std::vector<std::int32_t> archOf(const Actor& a) {
  const ActorConfig& c = a.config();
  std::vector<std::int32_t> v{c.kind == ActorKind::kGat ? 1 : 0,
                              c.obs.dim(),
                              c.obs.hist,
                              c.tanh_hidden ? 1 : 0,
                              c.attn_dn,
                              c.dk,
                              c.dh,
                              static_cast<std::int32_t>(c.hidden.size())};
  for (int w : c.hidden) v.push_back(w);
  return v;
}

const char* fieldName(std::size_t i) {
  static const char* names[] = {"actor kind (0 MLP, 1 GAT)",
                                "observation dim",
                                "action history",
                                "tanh hidden",
                                "attn_dn",
                                "dk",
                                "dh",
                                "hidden layer count"};
  return i < 8 ? names[i] : "hidden width";
}

}  // namespace

std::string serialiseActorParams(const Actor& actor, int uavs) {
  std::string out;
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  put(&kActorParamsMagic, 4);
  put(&kActorParamsVersion, 4);
  for (std::int32_t x : archOf(actor)) put(&x, 4);
  const std::int32_t u = uavs;
  put(&u, 4);
  const std::uint64_t n = actor.params().size();
  put(&n, 8);
  put(actor.params().values().data(), n * sizeof(float));
  return out;
}

ActorInitInfo initActorFrom(const std::string& bytes, const std::string& what, int uavs,
                            Actor& actor) {
  std::size_t pos = 0;
  auto fail = [&what](const std::string& why) -> void {
    throw std::runtime_error(what + ": " + why);
  };
  auto get = [&](void* p, std::size_t n) {
    if (pos + n > bytes.size()) fail("truncated actor parameter file");
    std::memcpy(p, bytes.data() + pos, n);
    pos += n;
  };
  std::uint32_t magic = 0, version = 0;
  get(&magic, 4);
  if (magic != kActorParamsMagic) fail("not an actor_params.bin file");
  get(&version, 4);
  if (version != kActorParamsVersion) {
    fail("actor parameter format " + std::to_string(version) + ", this trainer reads " +
         std::to_string(kActorParamsVersion));
  }
  const std::vector<std::int32_t> want = archOf(actor);
  for (std::size_t i = 0; i < want.size(); ++i) {
    std::int32_t got = 0;
    get(&got, 4);
    if (got != want[i]) {
      fail(std::string("architecture differs: ") + fieldName(i) + " " + std::to_string(got) +
           " in the file, " + std::to_string(want[i]) + " in this config");
    }
  }
  std::int32_t src_uavs = 0;
  get(&src_uavs, 4);
  std::uint64_t n = 0;
  get(&n, 8);
  if (n != actor.params().size()) {
    fail("parameter count " + std::to_string(n) + " in the file, " +
         std::to_string(actor.params().size()) + " in this config");
  }
  get(actor.params().values().data(), n * sizeof(float));
  if (pos != bytes.size()) fail("trailing bytes after the parameters");
  ActorInitInfo info;
  info.source_uavs = src_uavs;
  const ActorConfig& c = actor.config();
  if (src_uavs == 1 && uavs > 1 && c.kind == ActorKind::kMlp) {
    const Linear& first = actor.mlp().layers().front();
    actor.params().value(first.w).middleCols(c.obs.nbrOffset(), c.obs.k * c.obs.nbr_feat).setZero();
    info.neighbour_inputs_zeroed = true;
  } else if (src_uavs == 1 && uavs > 1 && c.kind == ActorKind::kGat) {
    // Alone, the attention only ever saw its own entry (v = 0): z = 0 and h = tanh(bo).
    // Wv = 0 keeps z = 0 with neighbours too, so h and the commands are the source's; Wv
    // (and through it Wq, Wk) then learns from the first update.
    actor.params().value(actor.attention().wv()).setZero();
    info.neighbour_inputs_zeroed = true;
  }
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  info.fnv1a = h;
  return info;
}

}  // namespace trainer
