#include "flight/core/status.hpp"

namespace flight {

const char* statusMessage(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidArgument:
      return "invalid argument";
    case Status::kNotInitialised:
      return "not initialised (init() missing or failed)";
    case Status::kBufferTooSmall:
      return "output buffer too small";
    case Status::kNonFiniteInput:
      return "non-finite input (NaN or inf)";
    case Status::kCapacityExceeded:
      return "compile-time capacity exceeded";
    case Status::kTruncated:
      return "weight file truncated";
    case Status::kBadMagic:
      return "weight file: wrong magic (not a .qw file)";
    case Status::kBadVersion:
      return "weight file: unsupported format version";
    case Status::kSizeMismatch:
      return "weight file: size field disagrees with buffer or descriptor";
    case Status::kCrcMismatch:
      return "weight file: CRC-32 mismatch (corrupted)";
    case Status::kBadVariant:
      return "weight file: unknown actor variant";
    case Status::kDimensionMismatch:
      return "weight file: dimension does not match this build's observation/action layout";
    case Status::kInconsistentDescriptor:
      return "weight file: inconsistent architecture descriptor";
    case Status::kAbsurdSize:
      return "weight file: dimension zero or above capacity";
    case Status::kNonFiniteWeight:
      return "weight file: NaN/inf bias or normalisation constant";
    case Status::kBadScale:
      return "weight file: int8 row scale NaN/inf, zero or negative";
    case Status::kBadObservationConfig:
      return "weight file: comm radius / goal clip not finite and positive";
    case Status::kBadProvenance:
      return "weight file: provenance string not NUL-terminated";
    case Status::kGoldenMismatch:
      return "weight file: boot self-test failed (golden output mismatch)";
    case Status::kBadPadding:
      return "weight file: non-zero padding bytes";
    case Status::kBadGoldenInput:
      return "weight file: golden input/output not finite or out of range";
    case Status::kBadHiddenActivation:
      return "weight file: unknown hidden-layer activation (neither ReLU nor tanh)";
    case Status::kBadActionHistory:
      return "weight file: action-history length above this build's capacity (kMaxActionHistory)";
    case Status::kStaleMessage:
      return "auction: message from another epoch/live set or old round";
    case Status::kUnknownBidder:
      return "auction: bidder not in the live set";
    case Status::kAuctionInconsistent:
      return "auction: peer assignment disagrees with local table";
    case Status::kAuctionNotConverged:
      return "auction: round cap reached without convergence";
    case Status::kActorOverflow:
      return "actor: finite input overflowed inside the int8 network (output saturated)";
  }
  return "unknown status";
}

}  // namespace flight
