#pragma once
// The network's hot kernels (mat-vec and matrix panels, activations, GRU and LSTM steps) for
// several instruction sets in one binary, one set chosen once per process from the CPU:
//   avx512    AVX-512F + FMA + F16C, 16 lanes (where the CPU and OS have it)
//   avx2      AVX2 + FMA + F16C, 8 lanes
//   portable  Eigen's packets of the compiler's flags: SSE2 in a default x86-64 build, AVX2 under
//             -march=x86-64-v3, WebAssembly SIMD under emscripten, NEON on ARM
// The kernels are written once (kernels_impl.hpp, over a small set of packet operations) and
// compiled per instruction set under `#pragma GCC target` / `#pragma clang attribute`, so the
// headers need no -march flag. Only GCC and clang on x86 get the wide sets; MSVC, emscripten and
// other targets (or FRETHAND_PORTABLE_KERNELS defined) compile the portable set alone.
//
// FRETHAND_KERNELS=portable|avx2|avx512 in the environment forces a set (the test that compares
// the native build with the WebAssembly module bit for bit runs with `portable`); a set the CPU
// lacks, or an unknown name, is reported on stderr and the best one is used.
//
// Every layer pads its rows to whole packets of the chosen set (padded()), so a model is built
// for the process's set; weights may be kept as IEEE half precision (F16C conversion in the
// wide kernels), summed in fp32.
#include "frethand/nn/activations.hpp"

// GCC 12's AVX-512 intrinsics trip -W(maybe-)uninitialized inside Eigen's packet functions and
// ours (GCC PR 105593); Eigen's packet types as template arguments trip -Wignored-attributes.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wignored-attributes"
#endif
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if !defined(FRETHAND_PORTABLE_KERNELS) && (defined(__GNUC__) || defined(__clang__)) &&            \
    (defined(__x86_64__) || defined(__i386__)) && !defined(__EMSCRIPTEN__)
#define FRETHAND_WIDE_KERNELS 1
#include <cpuid.h>
#include <immintrin.h>
#else
#define FRETHAND_WIDE_KERNELS 0
#endif

namespace frethand::nn {

enum class Isa : std::uint8_t { portable, avx2, avx512 };

inline const char* isa_name(Isa i) {
  switch (i) {
  case Isa::portable: return "portable";
  case Isa::avx2: return "avx2";
  case Isa::avx512: return "avx512";
  }
  return "unknown";
}

// A weight matrix packed column-major (leading dimension rows), as kernel arguments.
template <class W> struct MatrixView {
  const W* w;
  const float* b; // bias, rows floats (may be null for matmul)
  int rows;       // padded output rows
  int k;          // input rows read
};

// The kernels for one weight type (float, or std::uint16_t holding IEEE half precision).
template <class W> struct WeightKernels {
  // Y (rows x batch, ld ldy) = bias + W X (k x batch, ld ldx); bias may be null.
  void (*matmul)(const W* w, int rows, int k, const float* x, int ldx, int batch, float* y, int ldy,
                 const float* bias) noexcept;
  // y = bias + W x for one column whose non-zero rows are nz[0..count).
  void (*matvec_sparse)(const W* w, int rows, int count, const float* x, const int* nz, float* y,
                        const float* bias) noexcept;
  // One GRU step of one hand with PG = index + 1 packets per gate, [fast activations]: gi =
  // layer 0's hoisted W_ih x + b_ih or null (then W_ih x from x); h_prev null at the first frame.
  void (*gru_fused[4][2])(const MatrixView<W>& ih, const float* x, const float* gi,
                          const MatrixView<W>& hh, const float* h_prev, float* h) noexcept;
};

struct Kernels {
  Isa isa;
  int lanes;
  bool half_weights; // f16 holds kernels (the portable set keeps fp32)
  WeightKernels<float> f32;
  WeightKernels<std::uint16_t> f16;
  void (*activate)(Activation a, bool fast, float* data, std::size_t n) noexcept;
  // GRU / LSTM gate math of one hand from its gate pre-activations gi, gh (gates x hp rows).
  void (*gru_step[2])(int hp, const float* gi, const float* gh, const float* h_prev,
                      float* h) noexcept;
  void (*lstm_step[2])(int hp, const float* gi, const float* gh, float* c, float* h) noexcept;
  // Independent FMA chains on full packets, `reps` FMAs each: the benchmark's FMA peak of these
  // registers. Returns the flops done; *sink receives a result so that nothing is optimised away.
  double (*fma_peak_loop)(int reps, float* sink) noexcept;
};

} // namespace frethand::nn

// ---- the portable set: Eigen's packets ----
namespace frethand::nn::isa_portable {
struct Ops {
  using P = Eigen::internal::packet_traits<float>::type;
  using PI = Eigen::internal::unpacket_traits<P>::integer_packet;
  static constexpr int lanes = Eigen::internal::packet_traits<float>::size;
#ifdef EIGEN_VECTORIZE_FMA
  static constexpr bool fused = true;
#else
  static constexpr bool fused = false;
#endif
  static constexpr Isa isa = Isa::portable;
  static EIGEN_ALWAYS_INLINE P load(const float* p) { return Eigen::internal::pload<P>(p); }
  static EIGEN_ALWAYS_INLINE void store(float* p, P v) { Eigen::internal::pstore(p, v); }
  static EIGEN_ALWAYS_INLINE P set1(float v) { return Eigen::internal::pset1<P>(v); }
  static EIGEN_ALWAYS_INLINE P add(P a, P b) { return Eigen::internal::padd(a, b); }
  static EIGEN_ALWAYS_INLINE P sub(P a, P b) { return Eigen::internal::psub(a, b); }
  static EIGEN_ALWAYS_INLINE P mul(P a, P b) { return Eigen::internal::pmul(a, b); }
  static EIGEN_ALWAYS_INLINE P div(P a, P b) { return Eigen::internal::pdiv(a, b); }
  static EIGEN_ALWAYS_INLINE P min(P a, P b) { return Eigen::internal::pmin(a, b); }
  static EIGEN_ALWAYS_INLINE P max(P a, P b) { return Eigen::internal::pmax(a, b); }
  static EIGEN_ALWAYS_INLINE P fmadd(P a, P b, P c) { return Eigen::internal::pmadd(a, b, c); }
  static EIGEN_ALWAYS_INLINE P abs(P a) { return Eigen::internal::pabs(a); }
  static EIGEN_ALWAYS_INLINE P floor(P a) { return Eigen::internal::pfloor(a); }
  // a < b ? then : otherwise, per lane.
  static EIGEN_ALWAYS_INLINE P select_lt(P a, P b, P then, P otherwise) {
    return Eigen::internal::pselect(Eigen::internal::pcmp_lt(a, b), then, otherwise);
  }
  // 2^n for integral n in [-126, 127], built in the exponent bits.
  static EIGEN_ALWAYS_INLINE P pow2(P n) {
    using namespace Eigen::internal;
    const PI e = padd(pcast<P, PI>(n), pset1<PI>(127));
    return preinterpret<P>(plogical_shift_left<23>(e));
  }
  static EIGEN_ALWAYS_INLINE P load_weights(const float* p) { return load(p); }
};
} // namespace frethand::nn::isa_portable

#define FRETHAND_KERNEL_NS isa_portable
#include "frethand/nn/kernels_impl.hpp"
#undef FRETHAND_KERNEL_NS

#if FRETHAND_WIDE_KERNELS
#define FRETHAND_OP static inline __attribute__((always_inline))
// Every function defined between these compiles for the instruction set `isa`.
#define FRETHAND_PRAGMA(x) _Pragma(#x)
#if defined(__clang__)
#define FRETHAND_TARGET_BEGIN(isa)                                                                 \
  FRETHAND_PRAGMA(clang attribute push(__attribute__((target(isa))), apply_to = function))
#define FRETHAND_TARGET_END FRETHAND_PRAGMA(clang attribute pop)
#else
#define FRETHAND_TARGET_BEGIN(isa)                                                                 \
  FRETHAND_PRAGMA(GCC push_options) FRETHAND_PRAGMA(GCC target(isa))
#define FRETHAND_TARGET_END FRETHAND_PRAGMA(GCC pop_options)
#endif

// The operations whose intrinsics differ only in their width (_mm256_*, _mm512_*). min and max
// take their operands reversed: std::min(a, b), as Eigen's.
#define FRETHAND_X86_OPS(mm, bits)                                                                 \
  FRETHAND_OP P load(const float* p) { return mm##_load_ps(p); }                                   \
  FRETHAND_OP void store(float* p, P v) { mm##_store_ps(p, v); }                                   \
  FRETHAND_OP P set1(float v) { return mm##_set1_ps(v); }                                          \
  FRETHAND_OP P add(P a, P b) { return mm##_add_ps(a, b); }                                        \
  FRETHAND_OP P sub(P a, P b) { return mm##_sub_ps(a, b); }                                        \
  FRETHAND_OP P mul(P a, P b) { return mm##_mul_ps(a, b); }                                        \
  FRETHAND_OP P div(P a, P b) { return mm##_div_ps(a, b); }                                        \
  FRETHAND_OP P min(P a, P b) { return mm##_min_ps(b, a); }                                        \
  FRETHAND_OP P max(P a, P b) { return mm##_max_ps(b, a); }                                        \
  FRETHAND_OP P fmadd(P a, P b, P c) { return mm##_fmadd_ps(a, b, c); }                            \
  /* 2^n for integral n in [-126, 127], built in the exponent bits */                              \
  FRETHAND_OP P pow2(P n) {                                                                        \
    const auto e = mm##_add_epi32(mm##_cvttps_epi32(n), mm##_set1_epi32(127));                     \
    return mm##_castsi##bits##_ps(mm##_slli_epi32(e, 23));                                         \
  }                                                                                                \
  FRETHAND_OP P load_weights(const float* p) { return load(p); }

FRETHAND_TARGET_BEGIN("avx2,fma,f16c")
namespace frethand::nn::isa_avx2 {
struct Ops {
  using P = __m256;
  static constexpr int lanes = 8;
  static constexpr bool fused = true;
  static constexpr Isa isa = Isa::avx2;
  FRETHAND_X86_OPS(_mm256, 256)
  FRETHAND_OP P abs(P a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.f), a); }
  FRETHAND_OP P floor(P a) { return _mm256_floor_ps(a); }
  FRETHAND_OP P select_lt(P a, P b, P then, P otherwise) {
    return _mm256_blendv_ps(otherwise, then, _mm256_cmp_ps(a, b, _CMP_LT_OQ));
  }
  FRETHAND_OP P load_weights(const std::uint16_t* p) {
    return _mm256_cvtph_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(p)));
  }
};
} // namespace frethand::nn::isa_avx2
#define FRETHAND_KERNEL_NS isa_avx2
#include "frethand/nn/kernels_impl.hpp"
#undef FRETHAND_KERNEL_NS
FRETHAND_TARGET_END

FRETHAND_TARGET_BEGIN("avx512f,avx2,fma,f16c")
namespace frethand::nn::isa_avx512 {
struct Ops {
  using P = __m512;
  static constexpr int lanes = 16;
  static constexpr bool fused = true;
  static constexpr Isa isa = Isa::avx512;
  FRETHAND_X86_OPS(_mm512, 512)
  FRETHAND_OP P abs(P a) { return _mm512_abs_ps(a); }
  FRETHAND_OP P floor(P a) {
    return _mm512_roundscale_ps(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  }
  FRETHAND_OP P select_lt(P a, P b, P then, P otherwise) {
    return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(a, b, _CMP_LT_OQ), otherwise, then);
  }
  FRETHAND_OP P load_weights(const std::uint16_t* p) {
    return _mm512_cvtph_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(p)));
  }
};
} // namespace frethand::nn::isa_avx512
#define FRETHAND_KERNEL_NS isa_avx512
#include "frethand/nn/kernels_impl.hpp"
#undef FRETHAND_KERNEL_NS
FRETHAND_TARGET_END

#undef FRETHAND_OP
#undef FRETHAND_X86_OPS
#undef FRETHAND_PRAGMA
#undef FRETHAND_TARGET_BEGIN
#undef FRETHAND_TARGET_END
#endif // FRETHAND_WIDE_KERNELS

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace frethand::nn {

namespace detail {
// Which wide sets this CPU and its OS run (__builtin_cpu_supports checks the OS's register state
// for AVX and AVX-512; F16C is read from CPUID, which clang 14's builtin does not name).
inline bool cpu_runs(Isa isa) {
#if FRETHAND_WIDE_KERNELS
  __builtin_cpu_init();
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & bit_F16C);
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && f16c;
  if (isa == Isa::avx2) return avx2;
  if (isa == Isa::avx512) return avx2 && __builtin_cpu_supports("avx512f");
#endif
  return isa == Isa::portable;
}

inline const Kernels& table(Isa isa) {
#if FRETHAND_WIDE_KERNELS
  if (isa == Isa::avx512) return isa_avx512::table();
  if (isa == Isa::avx2) return isa_avx2::table();
#endif
  static_cast<void>(isa);
  return isa_portable::table();
}

inline Isa best_isa() {
  for (Isa i : {Isa::avx512, Isa::avx2})
    if (cpu_runs(i)) return i;
  return Isa::portable;
}

inline const Kernels& select_kernels() {
  const char* forced = std::getenv("FRETHAND_KERNELS");
  if (!forced || !*forced) return table(best_isa());
  for (Isa i : {Isa::portable, Isa::avx2, Isa::avx512})
    if (std::strcmp(forced, isa_name(i)) == 0) {
      if (cpu_runs(i)) return table(i);
      std::fprintf(stderr,
                   "frethand: warning: FRETHAND_KERNELS=%s: this CPU or build has no %s "
                   "kernels, using %s\n",
                   forced, forced, isa_name(best_isa()));
      return table(best_isa());
    }
  std::fprintf(stderr,
               "frethand: warning: FRETHAND_KERNELS=%s is none of portable, avx2, avx512; "
               "using %s\n",
               forced, isa_name(best_isa()));
  return table(best_isa());
}
} // namespace detail

// The process's kernels, chosen on first use and fixed from then on.
inline const Kernels& kernels() {
  static const Kernels& chosen = detail::select_kernels();
  return chosen;
}

namespace simd {
// Rows are padded to whole packets of the chosen kernels everywhere (weights, activations).
inline int padded(int n) {
  const int lanes = kernels().lanes;
  return (n + lanes - 1) / lanes * lanes;
}
} // namespace simd

// In-place activation of n floats (n a multiple of kernels().lanes, data packet-aligned).
inline void apply(Activation a, bool fast, float* data, std::size_t n) noexcept {
  kernels().activate(a, fast, data, n);
}

} // namespace frethand::nn
