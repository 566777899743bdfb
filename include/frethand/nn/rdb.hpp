#pragma once
// Residual dense block (RDN, Zhang et al. 2018) with fully connected layers in place of the
// 3x3 convolutions, as the paper uses after the concatenation of its encoders (§5.3):
//   h_c = act(W_c [f, h_1, ..., h_{c-1}] + b_c),   c = 1..C   (densely connected layers)
//   f'  = f + W_fuse [f, h_1, ..., h_C] + b_fuse             (local feature fusion, 1x1 = dense,
//                                                             then local residual)
// weights_tool/network.py ResidualDenseBlock computes exactly this.
#include "frethand/nn/dense.hpp"

#include <vector>

namespace frethand::nn {

class ResidualDenseBlock {
public:
  ResidualDenseBlock() = default;
  // f: where the block input's G0 features sit in the block buffer (packet-aligned segments).
  // weights[c] [G, G0 + c G] and biases[c] [G] for c < C; fuse [G0, G0 + C G], PyTorch layout.
  ResidualDenseBlock(const Layout& f, int growth, const std::vector<const float*>& weights,
                     const std::vector<const float*>& biases, const float* fuse_weight,
                     const float* fuse_bias, WeightStorage storage = WeightStorage::f32)
      : f_(f) {
    Layout in = f;
    for (std::size_t c = 0; c < weights.size(); ++c) {
      layers_.emplace_back(weights[c], biases[c], growth, in, storage);
      offsets_.push_back(simd::padded(in.rows));
      in = in.then(Layout::dense(growth));
    }
    fuse_ = Dense(fuse_weight, fuse_bias, f, in, storage);
    rows_ = in.rows;
  }

  // Height of the block buffer: f's rows, then the C inner layers' outputs.
  int rows() const { return rows_; }
  const Layout& features() const { return f_; }
  std::size_t multiply_adds() const {
    std::size_t m = fuse_.multiply_adds();
    for (const Dense& d : layers_) m += d.multiply_adds();
    return m;
  }
  std::size_t bytes() const {
    std::size_t n = fuse_.bytes();
    for (const Dense& d : layers_) n += d.bytes();
    return n;
  }

  // In place on buf (rows() x batch, ld, top f rows = the input features); scratch holds
  // f.rows x batch floats, nz rows() ints. At batch 1 the layers skip zero inputs (ReLU outputs
  // are about half zeros; exact, the skipped terms are 0 * w), as the goal layer does.
  void forward(float* buf, int ld, int batch, Activation act, bool fast, float* scratch,
               int* nz) const noexcept {
    const int fr = f_.rows;
    if (batch == 1) {
      for (std::size_t c = 0; c < layers_.size(); ++c)
        layers_[c].forward_sparse(buf, nz, buf + offsets_[c], &act, fast);
      fuse_.forward_sparse(buf, nz, scratch, nullptr, fast);
    } else {
      for (std::size_t c = 0; c < layers_.size(); ++c)
        layers_[c].forward(buf, ld, batch, buf + offsets_[c], ld, &act, fast);
      fuse_.forward(buf, ld, batch, scratch, fr, nullptr, fast);
    }
    for (int b = 0; b < batch; ++b) {
      float* dst = buf + static_cast<std::size_t>(b) * ld;
      const float* add = scratch + static_cast<std::size_t>(b) * fr;
      for (int p = 0; p < fr; ++p) dst[p] += add[p];
    }
  }

private:
  Layout f_;
  int rows_ = 0;
  std::vector<Dense> layers_;
  std::vector<int> offsets_;
  Dense fuse_;
};

} // namespace frethand::nn
