#pragma once
// Errors in flight/core are values, never exceptions. Every defect that init() or a
// validator can find has its own enumerator, so a log line names exactly one cause.
#include <cstdint>

namespace flight {

enum class Status : uint8_t {
  kOk = 0,
  // --- argument / state errors -------------------------------------------------------
  kInvalidArgument,   // null pointer, negative count, out-of-range parameter
  kNotInitialised,    // step()/query before a successful init()
  kBufferTooSmall,    // caller buffer cannot hold the output (writer)
  kNonFiniteInput,    // NaN/inf in an input that must be finite
  kCapacityExceeded,  // more items than the compile-time capacity
  // --- weight file (.qw) ---------------------------------------------------------------
  kTruncated,               // fewer bytes than the header or the header's total_size
  kBadMagic,                // first 4 bytes are not "SWQW"
  kBadVersion,              // format version this build does not read
  kSizeMismatch,            // header total_size disagrees with the buffer or the descriptor
  kCrcMismatch,             // CRC-32 over the file does not match the stored one
  kBadVariant,              // architecture variant is neither MLP nor GAT
  kDimensionMismatch,       // a dimension disagrees with this build's observation/action layout
  kInconsistentDescriptor,  // fields contradict each other (e.g. MLP with d_k != 0)
  kAbsurdSize,              // a dimension is zero or above the compile-time capacity
  kNonFiniteWeight,         // NaN/inf in a bias or normalisation constant
  kBadScale,                // an int8 row scale that is NaN/inf, zero or negative
  kBadObservationConfig,    // comm radius / goal clip not finite and positive
  kBadProvenance,           // algo string not NUL-terminated
  kGoldenMismatch,          // boot self-test: actor output != stored golden output
  kBadPadding,              // reserved padding bytes are not zero
  kBadGoldenInput,          // stored golden input/output not finite or out of range
  // --- auction -------------------------------------------------------------------------
  kStaleMessage,         // bid from another epoch / live set; ignored
  kUnknownBidder,        // bidder id not in the live mask
  kAuctionInconsistent,  // a peer's claimed assignment disagrees with the local table
  kAuctionNotConverged,  // round cap reached (should never happen; tested)
  // --- actor ---------------------------------------------------------------------------
  kActorOverflow,  // a finite input overflowed inside the int8 actor; u saturated
  // --- weight file, format v2 fields (appended: earlier codes keep their numbers) -------
  kBadHiddenActivation,  // hidden-layer activation is neither ReLU nor tanh
  kBadActionHistory,     // action-history length above kMaxActionHistory
};

// Keep equal to the last enumerator (tables and the C facade iterate up to it).
constexpr Status kLastStatus = Status::kBadActionHistory;

// One-line, human-readable reason (static storage, never null).
const char* statusMessage(Status status);

}  // namespace flight
