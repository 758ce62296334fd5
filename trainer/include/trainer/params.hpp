#pragma once
// Flat parameter storage for one network. Every tensor of a network lives in one
// contiguous float vector (and its gradient in a second one) so that Adam, soft target
// updates, checkpoints and finite-difference checks are single loops over a flat array,
// and so that a target network is just a copy of the object.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

namespace trainer {

using Mat = Eigen::MatrixXf;  // column-major; batches are features x batch (one column per sample)
using Vec = Eigen::VectorXf;
using MatRef = Eigen::Ref<Mat>;
using CMatRef = Eigen::Ref<const Mat>;
using MatMap = Eigen::Map<Mat>;
using CMatMap = Eigen::Map<const Mat>;
using Rng = std::mt19937_64;
/// Float storage that Eigen maps: allocated at Eigen's packet alignment so that the
/// vectorised paths (and so the rounding of every reduction) do not depend on where the
/// heap happened to put the buffer. With plain std::vector the same seed trained to
/// different weights in two processes whose heaps differed by 16 bytes.
using FloatBuffer = std::vector<float, Eigen::aligned_allocator<float>>;

/// A tensor inside a ParamSet: column-major rows x cols starting at offset.
struct Block {
  int offset = 0;
  int rows = 0;
  int cols = 0;
  int size() const { return rows * cols; }
};

class ParamSet {
 public:
  /// Reserves a rows x cols tensor (zero-initialised once finalize() runs).
  Block add(int rows, int cols) {
    Block b{static_cast<int>(size_), rows, cols};
    size_ += static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
    value_.assign(size_, 0.0f);
    grad_.assign(size_, 0.0f);
    return b;
  }
  std::size_t size() const { return size_; }

  MatMap value(const Block& b) { return MatMap(value_.data() + b.offset, b.rows, b.cols); }
  CMatMap value(const Block& b) const { return CMatMap(value_.data() + b.offset, b.rows, b.cols); }
  MatMap grad(const Block& b) { return MatMap(grad_.data() + b.offset, b.rows, b.cols); }

  void zeroGrad() { std::fill(grad_.begin(), grad_.end(), 0.0f); }
  FloatBuffer& values() { return value_; }
  const FloatBuffer& values() const { return value_; }
  FloatBuffer& grads() { return grad_; }
  const FloatBuffer& grads() const { return grad_; }

  /// target <- (1 - tau) target + tau source (Polyak averaging of target networks).
  void softUpdateFrom(const ParamSet& source, float tau) {
    for (std::size_t i = 0; i < size_; ++i) value_[i] += tau * (source.value_[i] - value_[i]);
  }

 private:
  std::size_t size_ = 0;
  FloatBuffer value_;
  FloatBuffer grad_;
};

}  // namespace trainer
