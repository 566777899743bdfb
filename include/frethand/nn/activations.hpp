#pragma once
// Activations of the fretting-hand network (paper §5.3) on SIMD packets.
//
// Exact variants use Eigen's vectorised tanh and exp (within 1e-6 absolute of PyTorch on
// [-12, 12]); sigmoid(x) = (1 + tanh(x / 2)) / 2, elu(x) = x > 0 ? x : exp(x) - 1. The hot loops
// that call them are compiled with FRETHAND_FLATTEN so that Eigen's tanh is inlined: an
// out-of-line call inside the GRU step spills every accumulator (zmm registers are caller-saved).
// Fast variants, cheaper approximations with these measured maximum absolute errors
// (tests/nn_layers_test.cpp checks them against PyTorch on [-12, 12]):
//   tanh_fast     Lambert continued fraction 7/6, clamped at |x| = 4.97   <= 1.0e-4
//   sigmoid_fast  0.5 + 0.5 tanh_fast(x / 2)                              <= 5.0e-5
//   elu_fast      exp(x) - 1 with 2^f as a cubic                          <= 2.0e-4
// GCC 12's AVX-512 intrinsics trip -W(maybe-)uninitialized inside Eigen's packet functions
// (GCC PR 105593); the diagnostic points into Eigen, so Eigen is included inside the pragma.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes" // Eigen's packet types as template arguments
#endif
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

namespace frethand::nn {

// Model file field "activation" (docs/model_format.md §3).
enum class Activation : std::uint32_t { relu = 0, elu = 1, tanh = 2, sigmoid = 3 };

namespace simd {
using Packet = Eigen::internal::packet_traits<float>::type;
constexpr int kLanes = Eigen::internal::packet_traits<float>::size;
using Eigen::internal::padd;
using Eigen::internal::pdiv;
using Eigen::internal::pload;
using Eigen::internal::pmadd;
using Eigen::internal::pmax;
using Eigen::internal::pmin;
using Eigen::internal::pmul;
using Eigen::internal::pset1;
using Eigen::internal::pstore;
using Eigen::internal::psub;

// Rows are padded to whole packets everywhere (weights, activations).
constexpr int padded(int n) { return (n + kLanes - 1) / kLanes * kLanes; }

#define FRETHAND_SIMD EIGEN_ALWAYS_INLINE Packet
#if defined(__GNUC__)
#define FRETHAND_FLATTEN __attribute__((flatten))
#else
#define FRETHAND_FLATTEN
#endif

using PacketI = Eigen::internal::unpacket_traits<Packet>::integer_packet;

// 2^n for integral n in [-126, 127] (n held as float), built in the exponent bits.
FRETHAND_SIMD pow2(Packet n) {
  using namespace Eigen::internal;
  const PacketI e = padd(pcast<Packet, PacketI>(n), pset1<PacketI>(127));
  return preinterpret<Packet>(plogical_shift_left<23>(e));
}

FRETHAND_SIMD relu(Packet x) { return pmax(x, pset1<Packet>(0.f)); }
FRETHAND_SIMD tanh_exact(Packet x) { return Eigen::internal::ptanh(x); }
// sigmoid(x) = (1 + tanh(x / 2)) / 2: branch-free, and within 1e-7 of PyTorch's sigmoid.
FRETHAND_SIMD sigmoid_exact(Packet x) {
  const Packet half = pset1<Packet>(0.5f);
  return pmadd(half, tanh_exact(pmul(half, x)), half);
}
FRETHAND_SIMD elu_select(Packet x, Packet expm1) {
  const Packet positive = Eigen::internal::pcmp_lt(pset1<Packet>(0.f), x);
  return Eigen::internal::pselect(positive, x, expm1);
}
FRETHAND_SIMD elu_exact(Packet x) {
  // exp(x) - 1 instead of expm1: the absolute error is below 1e-7 for x <= 0.
  return elu_select(x,
                    psub(Eigen::internal::pexp(pmin(x, pset1<Packet>(0.f))), pset1<Packet>(1.f)));
}

FRETHAND_SIMD tanh_fast(Packet x) {
  x = pmin(pmax(x, pset1<Packet>(-4.97f)), pset1<Packet>(4.97f));
  const Packet x2 = pmul(x, x);
  const Packet num = pmadd(x2, pmadd(x2, padd(x2, pset1<Packet>(378.f)), pset1<Packet>(17325.f)),
                           pset1<Packet>(135135.f));
  const Packet den = pmadd(
      x2, pmadd(x2, pmadd(x2, pset1<Packet>(28.f), pset1<Packet>(3150.f)), pset1<Packet>(62370.f)),
      pset1<Packet>(135135.f));
  const Packet y = pdiv(pmul(x, num), den);
  return pmin(pmax(y, pset1<Packet>(-1.f)), pset1<Packet>(1.f));
}
FRETHAND_SIMD sigmoid_fast(Packet x) {
  const Packet half = pset1<Packet>(0.5f);
  return pmadd(half, tanh_fast(pmul(half, x)), half);
}
FRETHAND_SIMD elu_fast(Packet x) {
  // exp(x) = 2^n 2^f, n = floor(x log2 e), 2^f ~ 1 + f (c1 + f (c2 + f c3)) on [0, 1).
  const Packet t =
      pmul(pmax(pmin(x, pset1<Packet>(0.f)), pset1<Packet>(-87.f)), pset1<Packet>(1.44269504f));
  const Packet n = Eigen::internal::pfloor(t);
  const Packet f = psub(t, n);
  const Packet p = pmadd(f,
                         pmadd(f, pmadd(f, pset1<Packet>(0.07632499f), pset1<Packet>(0.22830876f)),
                               pset1<Packet>(0.69503605f)),
                         pset1<Packet>(1.f));
  return elu_select(x, psub(pmul(p, pow2(n)), pset1<Packet>(1.f)));
}

template <Activation A, bool Fast> FRETHAND_SIMD activate(Packet x) {
  if constexpr (A == Activation::relu)
    return relu(x);
  else if constexpr (A == Activation::elu)
    return Fast ? elu_fast(x) : elu_exact(x);
  else if constexpr (A == Activation::tanh)
    return Fast ? tanh_fast(x) : tanh_exact(x);
  else
    return Fast ? sigmoid_fast(x) : sigmoid_exact(x);
}

template <bool Fast> FRETHAND_SIMD sigmoid(Packet x) {
  return Fast ? sigmoid_fast(x) : sigmoid_exact(x);
}
template <bool Fast> FRETHAND_SIMD tanh(Packet x) { return Fast ? tanh_fast(x) : tanh_exact(x); }

template <Activation A, bool Fast>
FRETHAND_FLATTEN void apply_n(float* data, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += kLanes)
    pstore(data + i, activate<A, Fast>(pload<Packet>(data + i)));
}
} // namespace simd

// In-place activation of n floats (n a multiple of simd::kLanes, data packet-aligned).
inline void apply(Activation a, bool fast, float* data, std::size_t n) noexcept {
  using simd::apply_n;
  switch (a) {
  case Activation::relu: return apply_n<Activation::relu, false>(data, n);
  case Activation::elu:
    return fast ? apply_n<Activation::elu, true>(data, n)
                : apply_n<Activation::elu, false>(data, n);
  case Activation::tanh:
    return fast ? apply_n<Activation::tanh, true>(data, n)
                : apply_n<Activation::tanh, false>(data, n);
  case Activation::sigmoid:
    return fast ? apply_n<Activation::sigmoid, true>(data, n)
                : apply_n<Activation::sigmoid, false>(data, n);
  }
}

} // namespace frethand::nn

#undef FRETHAND_SIMD

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
