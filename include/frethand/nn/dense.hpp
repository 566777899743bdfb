#pragma once
// Fully connected layer and the packed weight matrix every layer of the network runs on.
//
// Data layout (all layers): a batch of B hands is a column-major matrix, one column per hand,
// rows padded to whole packets of the process's kernels (nn/kernels.hpp), 64-byte aligned.
// Weights are repacked at load time into column-major panels with the same padding, as fp32 or
// as IEEE half precision (WeightStorage), so that batch 1 is a register-resident mat-vec and
// batch B a register-blocked matrix product. Padded weight rows and columns are zero, so padded
// lanes stay finite.
#include "frethand/nn/kernels.hpp"
#include "frethand/nn/model_file.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

namespace frethand::nn {

// A 64-byte aligned array, zero-initialised, allocated once at load time.
template <class T> class Aligned {
public:
  Aligned() = default;
  explicit Aligned(std::size_t n) : size_(n) {
    if (n == 0) return;
    const std::size_t bytes = (n * sizeof(T) + 63) / 64 * 64;
    data_.reset(static_cast<T*>(std::aligned_alloc(64, bytes)));
    if (!data_) throw std::bad_alloc();
    std::memset(data_.get(), 0, bytes);
  }
  T* data() noexcept { return data_.get(); }
  const T* data() const noexcept { return data_.get(); }
  std::size_t size() const noexcept { return size_; }

private:
  struct Free {
    void operator()(T* p) const noexcept { std::free(p); }
  };
  std::unique_ptr<T, Free> data_;
  std::size_t size_ = 0;
};
using AlignedFloats = Aligned<float>;

// How a layer keeps its weights in memory. f16: IEEE half precision, converted to fp32 in the
// kernels (F16C) and summed in fp32; half the bytes to stream per frame. Kernels without the
// conversion (the portable set) keep the half-precision values as fp32: the same numbers.
enum class WeightStorage : std::uint8_t { f32, f16 };

// Where each logical row of an activation lives in its padded buffer, and the buffer's height.
// Concatenations (the RDB input) place each part at a packet-aligned offset.
struct Layout {
  std::vector<int> pos;
  int rows = 0;

  // n rows at 0..n-1, padded (or not, for caller-owned inputs that are only read).
  static Layout dense(int n, bool pad = true) {
    Layout l;
    for (int i = 0; i < n; ++i) l.pos.push_back(i);
    l.rows = pad ? simd::padded(n) : n;
    return l;
  }
  // This layout followed by another one starting at the next packet boundary.
  Layout then(const Layout& next) const {
    Layout l = *this;
    const int base = simd::padded(rows);
    for (int p : next.pos) l.pos.push_back(base + p);
    l.rows = base + next.rows;
    return l;
  }
  int size() const { return static_cast<int>(pos.size()); }
};

// A weight matrix [out, in] (PyTorch's row-major layout) repacked for the kernels, with output
// rows placed by `out` and input columns by `in`.
struct PackedMatrix {
  AlignedFloats w, b;
  Aligned<std::uint16_t> half; // the weights in half precision instead of w (WeightStorage::f16)
  int rows = 0;                // padded output rows
  int k = 0;                   // input rows read (up to the last real row of the input layout)

  PackedMatrix() = default;
  PackedMatrix(const float* weight, const float* bias, const Layout& out, const Layout& in,
               WeightStorage storage = WeightStorage::f32)
      : w(static_cast<std::size_t>(out.rows) * in.rows), b(out.rows), rows(out.rows),
        k(in.pos.empty() ? 0 : *std::max_element(in.pos.begin(), in.pos.end()) + 1) {
    // k stops at the last real input row: trailing padding is never multiplied.
    for (int r = 0; r < out.size(); ++r) {
      for (int c = 0; c < in.size(); ++c)
        w.data()[static_cast<std::size_t>(in.pos[c]) * rows + out.pos[r]] =
            weight[static_cast<std::size_t>(r) * in.size() + c];
      b.data()[out.pos[r]] = bias ? bias[r] : 0.f;
    }
    if (storage == WeightStorage::f16) {
      if (kernels().half_weights) half = Aligned<std::uint16_t>(w.size());
      for (std::size_t i = 0; i < w.size(); ++i) {
        const std::uint16_t h = float_to_half(w.data()[i]);
        if (half.size())
          half.data()[i] = h;
        else
          w.data()[i] = half_to_float(h);
      }
      if (half.size()) w = AlignedFloats();
    }
  }

  // Bytes of weights and biases held.
  std::size_t bytes() const {
    return (w.size() + b.size()) * sizeof(float) + half.size() * sizeof(std::uint16_t);
  }
  template <class W> MatrixView<W> view() const {
    if constexpr (std::is_same_v<W, float>)
      return {w.data(), b.data(), rows, k};
    else
      return {half.data(), b.data(), rows, k};
  }

  // y = W x + b for a batch (no activation).
  void apply(const float* x, int ldx, int batch, float* y, int ldy) const noexcept {
    if (half.size())
      kernels().f16.matmul(half.data(), rows, k, x, ldx, batch, y, ldy, b.data());
    else
      kernels().f32.matmul(w.data(), rows, k, x, ldx, batch, y, ldy, b.data());
  }
  // y = W x + b for one column whose non-zero rows are nz[0..count): the other weight columns
  // are not even read (sparse goal features, docs/architecture.md §5). Exact: skipped terms are
  // 0 * w.
  void apply_sparse(const float* x, const int* nz, int count, float* y) const noexcept {
    if (half.size())
      kernels().f16.matvec_sparse(half.data(), rows, count, x, nz, y, b.data());
    else
      kernels().f32.matvec_sparse(w.data(), rows, count, x, nz, y, b.data());
  }
};

// Fully connected layer y = act(W x + b) (or linear), PyTorch nn.Linear semantics.
class Dense {
public:
  Dense() = default;
  // weight [out, in] row-major, bias [out]; `in` says where input i sits in the input buffer.
  Dense(const float* weight, const float* bias, int out, const Layout& in,
        WeightStorage storage = WeightStorage::f32)
      : Dense(weight, bias, Layout::dense(out), in, storage) {}
  Dense(const float* weight, const float* bias, const Layout& out, const Layout& in,
        WeightStorage storage = WeightStorage::f32)
      : m_(weight, bias, out, in, storage), out_(out), in_count_(in.size()) {}

  const Layout& out_layout() const { return out_; }
  int out_rows() const { return m_.rows; }
  int in_rows() const { return m_.k; }
  std::size_t bytes() const { return m_.bytes(); }
  std::size_t multiply_adds() const {
    return static_cast<std::size_t>(out_.size()) * static_cast<std::size_t>(in_count_);
  }

  // One hand whose input is mostly zero: nz receives the indices of its non-zero inputs
  // (in_rows() ints of scratch); then as forward with batch 1.
  void forward_sparse(const float* x, int* nz, float* y, const Activation* act,
                      bool fast) const noexcept {
    int count = 0;
    for (int i = 0; i < m_.k; ++i) count += x[i] != 0.f; // vectorised: cheaper than the gather
    if (count * 8 > m_.k * 7) { // few zeros: skipping them saves less than the indexed loads cost
      m_.apply(x, m_.k, 1, y, m_.rows);
    } else {
      count = 0;
      for (int i = 0; i < m_.k; ++i) { // branch-free gather
        nz[count] = i;
        count += x[i] != 0.f;
      }
      m_.apply_sparse(x, nz, count, y);
    }
    if (act) apply(*act, fast, y, m_.rows);
  }

  // y (out_rows x batch, ld ldy, aligned) = W x + b, then the activation unless linear.
  void forward(const float* x, int ldx, int batch, float* y, int ldy, const Activation* act,
               bool fast) const noexcept {
    m_.apply(x, ldx, batch, y, ldy);
    if (act)
      for (int j = 0; j < batch; ++j)
        apply(*act, fast, y + static_cast<std::size_t>(j) * ldy, m_.rows);
  }

private:
  PackedMatrix m_;
  Layout out_;
  int in_count_ = 0;
};

} // namespace frethand::nn
