#pragma once
// Activations of the fretting-hand network (paper §5.3); computed on packets by the kernels of
// nn/kernels_impl.hpp.
//
// Exact variants follow Eigen 3.4's vectorised tanh and exp operation for operation (within 1e-6
// absolute of PyTorch on [-12, 12]); sigmoid(x) = (1 + tanh(x / 2)) / 2,
// elu(x) = x > 0 ? x : exp(x) - 1. The hot loops that call them are compiled with
// FRETHAND_FLATTEN so that tanh is inlined: an out-of-line call inside the GRU step spills every
// accumulator (zmm registers are caller-saved).
// Fast variants, cheaper approximations with these measured maximum absolute errors
// (tests/nn_layers_test.cpp checks them against PyTorch on [-12, 12]):
//   tanh_fast     Lambert continued fraction 7/6, clamped at |x| = 4.97   <= 1.0e-4
//   sigmoid_fast  0.5 + 0.5 tanh_fast(x / 2)                              <= 5.0e-5
//   elu_fast      exp(x) - 1 with 2^f as a cubic                          <= 2.0e-4
#include <cstdint>

namespace frethand::nn {

// Model file field "activation" (docs/model_format.md §3).
enum class Activation : std::uint32_t { relu = 0, elu = 1, tanh = 2, sigmoid = 3 };

} // namespace frethand::nn

#if defined(__GNUC__)
#define FRETHAND_FLATTEN __attribute__((flatten))
#else
#define FRETHAND_FLATTEN
#endif
