#include <trainer/export.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <unistd.h>

namespace trainer {
namespace {

std::vector<float> rowMajor(const ParamSet& p, const Block& b) {
  std::vector<float> out(static_cast<std::size_t>(b.size()));
  auto m = p.value(b);
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c) out[static_cast<std::size_t>(r * b.cols + c)] = m(r, c);
  return out;
}

}  // namespace

flight::FloatTensors ExportedTensors::view() const {
  flight::FloatTensors v;
  for (int i = 0; i < flight::kTensorCount; ++i) {
    v.t[static_cast<std::size_t>(i)] = data[static_cast<std::size_t>(i)].empty()
                                           ? nullptr
                                           : data[static_cast<std::size_t>(i)].data();
  }
  return v;
}

ExportedTensors exportTensors(const Actor& actor) {
  using flight::TensorId;
  ExportedTensors e;
  const ActorConfig& c = actor.config();
  const ParamSet& p = actor.params();
  const auto& layers = actor.mlp().layers();
  if (layers.size() != 3)
    throw std::invalid_argument("export: the flight core actor has 2 hidden layers");
  e.desc.variant =
      c.kind == ActorKind::kGat ? flight::ActorVariant::kGat : flight::ActorVariant::kMlp;
  e.desc.neighbour_dim = c.kind == ActorKind::kGat ? static_cast<std::uint32_t>(c.attn_dn) : 6u;
  e.desc.key_dim = c.kind == ActorKind::kGat ? static_cast<std::uint32_t>(c.dk) : 0u;
  e.desc.attn_dim = c.kind == ActorKind::kGat ? static_cast<std::uint32_t>(c.dh) : 0u;
  e.desc.hidden1 = static_cast<std::uint32_t>(layers[0].out);
  e.desc.hidden2 = static_cast<std::uint32_t>(layers[1].out);
  if (c.obs.hist < 0 || c.obs.hist > flight::kMaxActionHistory) {
    throw std::invalid_argument("export: action history above flight::kMaxActionHistory");
  }
  e.desc.action_history = static_cast<std::uint32_t>(c.obs.hist);
  e.desc.hidden_activation =
      c.tanh_hidden ? flight::HiddenActivation::kTanh : flight::HiddenActivation::kRelu;
  auto put = [&](TensorId id, std::vector<float> v) {
    e.data[static_cast<std::size_t>(id)] = std::move(v);
  };
  if (c.kind == ActorKind::kGat) {
    const Attention& att = actor.attention();
    put(TensorId::kWq, rowMajor(p, att.wq()));
    put(TensorId::kWk, rowMajor(p, att.wk()));
    put(TensorId::kWv, rowMajor(p, att.wv()));
    put(TensorId::kWo, rowMajor(p, att.out().w));
    put(TensorId::kBo, rowMajor(p, att.out().b));
  }
  put(TensorId::kW1, rowMajor(p, layers[0].w));
  put(TensorId::kB1, rowMajor(p, layers[0].b));
  put(TensorId::kW2, rowMajor(p, layers[1].w));
  put(TensorId::kB2, rowMajor(p, layers[1].b));
  put(TensorId::kW3, rowMajor(p, layers[2].w));
  put(TensorId::kB3, rowMajor(p, layers[2].b));
  return e;
}

std::vector<std::uint8_t> buildWeightFile(const Actor& actor, const flight::Normalisation& norm,
                                          const flight::ObservationConfig& obs_cfg,
                                          const flight::Provenance& prov) {
  const ExportedTensors t = exportTensors(actor);
  flight::WeightFileSource src;
  src.desc = t.desc;
  src.tensors = t.view();
  src.obs_config = obs_cfg;
  src.norm = norm;
  src.provenance = prov;
  std::size_t need = 0;
  flight::writeWeightFile(src, nullptr, 0, &need);
  if (need == 0) throw std::runtime_error("export: invalid actor descriptor");
  std::vector<std::uint8_t> bytes(need);
  std::size_t written = 0;
  const flight::Status s = flight::writeWeightFile(src, bytes.data(), bytes.size(), &written);
  if (s != flight::Status::kOk)
    throw std::runtime_error(std::string("export: ") + flight::statusMessage(s));
  bytes.resize(written);
  return bytes;
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": " + std::strerror(errno));
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (w < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw std::runtime_error(tmp + ": write: " + std::strerror(errno));
    }
    off += static_cast<std::size_t>(w);
  }
  // fsync before rename: after a crash the new name never points at a half-written file.
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error(tmp + ": fsync/close failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": rename: " + std::strerror(errno));
}

void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  writeFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

std::vector<std::uint8_t> readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                   std::istreambuf_iterator<char>());
}

}  // namespace trainer
