#include "flight/core/actor_spec.hpp"

namespace flight {

int historyInputDim(const ActorDescriptor& desc) {
  return kActionDim * static_cast<int>(desc.action_history);
}

int firstLayerInputDim(const ActorDescriptor& desc) {
  return (desc.variant == ActorVariant::kGat ? kSelfDim + static_cast<int>(desc.attn_dim)
                                             : kMlpInputDim) +
         historyInputDim(desc);
}

TensorShape tensorShape(const ActorDescriptor& desc, TensorId id) {
  const bool gat = desc.variant == ActorVariant::kGat;
  const int dk = static_cast<int>(desc.key_dim);
  const int dh = static_cast<int>(desc.attn_dim);
  const int dn = static_cast<int>(desc.neighbour_dim);
  const int h1 = static_cast<int>(desc.hidden1);
  const int h2 = static_cast<int>(desc.hidden2);
  const int na = static_cast<int>(desc.action_dim);
  switch (id) {
    case TensorId::kWq:
      return gat ? TensorShape{dk, kStateQueryDim, false} : TensorShape{};
    case TensorId::kWk:
      return gat ? TensorShape{dk, dn, false} : TensorShape{};
    case TensorId::kWv:
      return gat ? TensorShape{dk, dn, false} : TensorShape{};
    case TensorId::kWo:
      return gat ? TensorShape{dh, dk, false} : TensorShape{};
    case TensorId::kBo:
      return gat ? TensorShape{dh, 1, true} : TensorShape{};
    case TensorId::kW1:
      return TensorShape{h1, firstLayerInputDim(desc), false};
    case TensorId::kB1:
      return TensorShape{h1, 1, true};
    case TensorId::kW2:
      return TensorShape{h2, h1, false};
    case TensorId::kB2:
      return TensorShape{h2, 1, true};
    case TensorId::kW3:
      return TensorShape{na, h2, false};
    case TensorId::kB3:
      return TensorShape{na, 1, true};
    case TensorId::kCount:
      break;
  }
  return TensorShape{};
}

Status validateDescriptor(const ActorDescriptor& desc) {
  if (desc.variant != ActorVariant::kGat && desc.variant != ActorVariant::kMlp) {
    return Status::kBadVariant;
  }
  if (desc.hidden_activation != HiddenActivation::kRelu &&
      desc.hidden_activation != HiddenActivation::kTanh) {
    return Status::kBadHiddenActivation;
  }
  if (desc.action_history > static_cast<uint32_t>(kMaxActionHistory)) {
    return Status::kBadActionHistory;
  }
  // Zero or beyond-capacity sizes first: they are "absurd" whatever the variant says.
  if (desc.hidden1 == 0 || desc.hidden1 > kMaxHidden || desc.hidden2 == 0 ||
      desc.hidden2 > kMaxHidden || desc.self_dim == 0 || desc.self_dim > 1024 ||
      desc.action_dim == 0 || desc.action_dim > 64 || desc.max_neighbours > kMaxAgents ||
      desc.neighbour_dim > 64 || desc.key_dim > kMaxAttnDim || desc.attn_dim > kMaxAttnDim) {
    return Status::kAbsurdSize;
  }
  if (desc.self_dim != kSelfDim || desc.action_dim != kActionDim ||
      desc.max_neighbours != kMaxNeighbours) {
    return Status::kDimensionMismatch;
  }
  if (desc.variant == ActorVariant::kGat) {
    if (desc.key_dim == 0 || desc.attn_dim == 0) return Status::kAbsurdSize;
    if (desc.neighbour_dim != 3 && desc.neighbour_dim != kNeighbourDim) {
      return Status::kInconsistentDescriptor;
    }
  } else {
    if (desc.key_dim != 0 || desc.attn_dim != 0 || desc.neighbour_dim != kNeighbourDim) {
      return Status::kInconsistentDescriptor;
    }
  }
  return Status::kOk;
}

}  // namespace flight
