// The network's kernels over one instruction set's packet operations `Ops`. kernels.hpp includes
// this file once per set, inside that set's target region, with FRETHAND_KERNEL_NS naming the
// namespace that holds its Ops; hence no include guard. Everything here is inlined into the
// entry points that table() hands out (no lambdas: they would not inherit the target region
// under every compiler).
//
// Data layout (all layers): a batch of B hands is a column-major matrix, one column per hand,
// rows padded to whole packets, 64-byte aligned. Weights are packed column-major with the same
// padding (axpy form: broadcast one input value, FMA a packet of outputs), so that batch 1 is a
// register-resident mat-vec and batch B a register-blocked matrix product.

namespace frethand::nn::FRETHAND_KERNEL_NS {

using P = Ops::P;
constexpr int kLanes = Ops::lanes;

// ---- activations (nn/activations.hpp lists them and their errors) ----

EIGEN_ALWAYS_INLINE P relu(P x) { return Ops::max(x, Ops::set1(0.f)); }

// Eigen 3.4's rational tanh (generic_fast_tanh_float) operation for operation, so the portable
// set computes what Eigen's ptanh computes; within 1e-6 of PyTorch on [-12, 12].
EIGEN_ALWAYS_INLINE P tanh_exact(P a) {
  const float c = Ops::fused ? 7.99881172180175781f : 7.90531110763549805f;
  const P x = Ops::max(Ops::min(a, Ops::set1(c)), Ops::set1(-c));
  const P x2 = Ops::mul(x, x);
  P p = Ops::fmadd(x2, Ops::set1(-2.76076847742355e-16f), Ops::set1(2.00018790482477e-13f));
  p = Ops::fmadd(x2, p, Ops::set1(-8.60467152213735e-11f));
  p = Ops::fmadd(x2, p, Ops::set1(5.12229709037114e-08f));
  p = Ops::fmadd(x2, p, Ops::set1(1.48572235717979e-05f));
  p = Ops::fmadd(x2, p, Ops::set1(6.37261928875436e-04f));
  p = Ops::fmadd(x2, p, Ops::set1(4.89352455891786e-03f));
  p = Ops::mul(x, p);
  P q = Ops::fmadd(x2, Ops::set1(1.19825839466702e-06f), Ops::set1(1.18534705686654e-04f));
  q = Ops::fmadd(x2, q, Ops::set1(2.26843463243900e-03f));
  q = Ops::fmadd(x2, q, Ops::set1(4.89352518554385e-03f));
  return Ops::select_lt(Ops::abs(a), Ops::set1(0.0004f), x, Ops::div(p, q));
}
// sigmoid(x) = (1 + tanh(x / 2)) / 2: branch-free, and within 1e-7 of PyTorch's sigmoid.
EIGEN_ALWAYS_INLINE P sigmoid_exact(P x) {
  const P half = Ops::set1(0.5f);
  return Ops::fmadd(half, tanh_exact(Ops::mul(half, x)), half);
}
EIGEN_ALWAYS_INLINE P elu_select(P x, P expm1) {
  return Ops::select_lt(Ops::set1(0.f), x, x, expm1);
}
// exp(x) for x <= 0 as Eigen 3.4's pexp_float (Cephes), clamped at -87 so that 2^m stays normal
// (exp(-87) - 1 is -1 in float anyway).
EIGEN_ALWAYS_INLINE P exp_nonpositive(P x) {
  x = Ops::max(Ops::min(x, Ops::set1(0.f)), Ops::set1(-87.f));
  const P m = Ops::floor(Ops::fmadd(x, Ops::set1(1.44269504088896341f), Ops::set1(0.5f)));
  P r = Ops::fmadd(m, Ops::set1(-0.693359375f), x);
  r = Ops::fmadd(m, Ops::set1(2.12194440e-4f), r);
  const P r2 = Ops::mul(r, r), r3 = Ops::mul(r2, r);
  P y = Ops::fmadd(Ops::set1(1.9875691500E-4f), r, Ops::set1(1.3981999507E-3f));
  P y1 = Ops::fmadd(Ops::set1(4.1665795894E-2f), r, Ops::set1(1.6666665459E-1f));
  const P y2 = Ops::add(r, Ops::set1(1.f));
  y = Ops::fmadd(y, r, Ops::set1(8.3334519073E-3f));
  y1 = Ops::fmadd(y1, r, Ops::set1(5.0000001201E-1f));
  y = Ops::fmadd(y, r3, y1);
  y = Ops::fmadd(y, r2, y2);
  return Ops::mul(y, Ops::pow2(m));
}
// exp(x) - 1 instead of expm1: the absolute error is below 1e-7 for x <= 0.
EIGEN_ALWAYS_INLINE P elu_exact(P x) {
  return elu_select(x, Ops::sub(exp_nonpositive(x), Ops::set1(1.f)));
}

EIGEN_ALWAYS_INLINE P tanh_fast(P x) {
  x = Ops::min(Ops::max(x, Ops::set1(-4.97f)), Ops::set1(4.97f));
  const P x2 = Ops::mul(x, x);
  const P num = Ops::fmadd(x2, Ops::fmadd(x2, Ops::add(x2, Ops::set1(378.f)), Ops::set1(17325.f)),
                           Ops::set1(135135.f));
  const P den = Ops::fmadd(
      x2, Ops::fmadd(x2, Ops::fmadd(x2, Ops::set1(28.f), Ops::set1(3150.f)), Ops::set1(62370.f)),
      Ops::set1(135135.f));
  const P y = Ops::div(Ops::mul(x, num), den);
  return Ops::min(Ops::max(y, Ops::set1(-1.f)), Ops::set1(1.f));
}
EIGEN_ALWAYS_INLINE P sigmoid_fast(P x) {
  const P half = Ops::set1(0.5f);
  return Ops::fmadd(half, tanh_fast(Ops::mul(half, x)), half);
}
EIGEN_ALWAYS_INLINE P elu_fast(P x) {
  // exp(x) = 2^n 2^f, n = floor(x log2 e), 2^f ~ 1 + f (c1 + f (c2 + f c3)) on [0, 1).
  const P t =
      Ops::mul(Ops::max(Ops::min(x, Ops::set1(0.f)), Ops::set1(-87.f)), Ops::set1(1.44269504f));
  const P n = Ops::floor(t);
  const P f = Ops::sub(t, n);
  const P p =
      Ops::fmadd(f,
                 Ops::fmadd(f, Ops::fmadd(f, Ops::set1(0.07632499f), Ops::set1(0.22830876f)),
                            Ops::set1(0.69503605f)),
                 Ops::set1(1.f));
  return elu_select(x, Ops::sub(Ops::mul(p, Ops::pow2(n)), Ops::set1(1.f)));
}

template <bool Fast> EIGEN_ALWAYS_INLINE P sigmoid(P x) {
  return Fast ? sigmoid_fast(x) : sigmoid_exact(x);
}
template <bool Fast> EIGEN_ALWAYS_INLINE P tanh(P x) { return Fast ? tanh_fast(x) : tanh_exact(x); }

template <Activation A, bool Fast> EIGEN_ALWAYS_INLINE P activate(P x) {
  if constexpr (A == Activation::relu)
    return relu(x);
  else if constexpr (A == Activation::elu)
    return Fast ? elu_fast(x) : elu_exact(x);
  else if constexpr (A == Activation::tanh)
    return tanh<Fast>(x);
  else
    return sigmoid<Fast>(x);
}

template <Activation A, bool Fast>
EIGEN_ALWAYS_INLINE void activate_n(float* data, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += kLanes)
    Ops::store(data + i, activate<A, Fast>(Ops::load(data + i)));
}

FRETHAND_FLATTEN inline void activate_all(Activation a, bool fast, float* data,
                                          std::size_t n) noexcept {
  switch (a) {
  case Activation::relu: return activate_n<Activation::relu, false>(data, n);
  case Activation::elu:
    return fast ? activate_n<Activation::elu, true>(data, n)
                : activate_n<Activation::elu, false>(data, n);
  case Activation::tanh:
    return fast ? activate_n<Activation::tanh, true>(data, n)
                : activate_n<Activation::tanh, false>(data, n);
  case Activation::sigmoid:
    return fast ? activate_n<Activation::sigmoid, true>(data, n)
                : activate_n<Activation::sigmoid, false>(data, n);
  }
}

// ---- dense panels ----

// acc[i][j] += W[:, kk] (packet i) * X[kk, j] for MR packets and NR columns.
template <class W, int MR, int NR>
EIGEN_ALWAYS_INLINE void tile_step(const W* w, int ldw, int kk, const float* x, int ldx,
                                   P (&acc)[MR][NR]) {
  P wv[MR];
  for (int i = 0; i < MR; ++i) wv[i] = Ops::load_weights(w + kk * ldw + i * kLanes);
  for (int j = 0; j < NR; ++j) {
    const P xv = Ops::set1(x[kk + j * ldx]);
    for (int i = 0; i < MR; ++i) acc[i][j] = Ops::fmadd(wv[i], xv, acc[i][j]);
  }
}

// Y[:, j] (MR packets) = bias + W * X[:, j] for NR columns j. S > 1 splits the k loop over S
// accumulator sets: a short mat-vec (few row packets, long k) is otherwise one long chain of
// dependent FMAs (latency-bound); S chains run in parallel and are summed at the end.
// With `nz`, k counts the listed input rows nz[0..k) (the non-zero ones); the rest are skipped.
template <class W, int MR, int NR, int S>
EIGEN_ALWAYS_INLINE void tile(const W* w, int ldw, int k, const float* x, int ldx, float* y,
                              int ldy, const float* bias, const int* nz) noexcept {
  P acc[S][MR][NR];
  for (int i = 0; i < MR; ++i) {
    const P b = bias ? Ops::load(bias + i * kLanes) : Ops::set1(0.f);
    for (int j = 0; j < NR; ++j) {
      acc[0][i][j] = b;
      for (int s = 1; s < S; ++s) acc[s][i][j] = Ops::set1(0.f);
    }
  }
  int kk = 0;
  if (nz) {
    for (; kk + S <= k; kk += S)
      for (int s = 0; s < S; ++s) tile_step<W, MR, NR>(w, ldw, nz[kk + s], x, ldx, acc[s]);
    for (; kk < k; ++kk) tile_step<W, MR, NR>(w, ldw, nz[kk], x, ldx, acc[0]);
  } else {
    for (; kk + S <= k; kk += S)
      for (int s = 0; s < S; ++s) tile_step<W, MR, NR>(w, ldw, kk + s, x, ldx, acc[s]);
    for (; kk < k; ++kk) tile_step<W, MR, NR>(w, ldw, kk, x, ldx, acc[0]);
  }
  for (int s = 1; s < S; ++s)
    for (int i = 0; i < MR; ++i)
      for (int j = 0; j < NR; ++j) acc[0][i][j] = Ops::add(acc[0][i][j], acc[s][i][j]);
  for (int j = 0; j < NR; ++j)
    for (int i = 0; i < MR; ++i) Ops::store(y + j * ldy + i * kLanes, acc[0][i][j]);
}

// A tile of MR packets and NR columns; a mat-vec (NR = 1) keeps about 12 accumulators in flight.
template <class W, int MR, int NR>
EIGEN_ALWAYS_INLINE void any_tile(const W* w, int ldw, int k, const float* x, int ldx, float* y,
                                  int ldy, const float* b, const int* nz) noexcept {
  constexpr int split = NR > 1 || MR >= 8 ? 1 : (12 / MR > 8 ? 8 : 12 / MR);
  tile<W, MR, NR, split>(w, ldw, k, x, ldx, y, ldy, b, nz);
}

// All row packets of NR columns: the widest tiles first, then the remainder in one tile.
template <class W, int MaxMR, int NR>
EIGEN_ALWAYS_INLINE void columns(const W* w, int packets, int k, const float* x, int ldx, float* y,
                                 int ldy, const float* bias, const int* nz) noexcept {
  static_assert(MaxMR <= 8, "the remainder switch covers tiles of 1..7 packets");
  const int ldw = packets * kLanes;
  int p = 0;
  for (; p + MaxMR <= packets; p += MaxMR)
    any_tile<W, MaxMR, NR>(w + p * kLanes, ldw, k, x, ldx, y + p * kLanes, ldy,
                           bias ? bias + p * kLanes : nullptr, nz);
  const int rest = packets - p;
  if (rest == 0) return;
  const float* b = bias ? bias + p * kLanes : nullptr;
  w += p * kLanes;
  y += p * kLanes;
  // Compile-time tile heights keep the accumulators in registers.
  switch (rest) {
  case 1: return any_tile<W, 1, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  case 2: return any_tile<W, 2, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  case 3: return any_tile<W, 3, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  case 4: return any_tile<W, 4, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  case 5: return any_tile<W, 5, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  case 6: return any_tile<W, 6, NR>(w, ldw, k, x, ldx, y, ldy, b, nz);
  default: return any_tile<W, 7, NR>(w, ldw, k, x, ldx, y, ldy, b, nz); // rest < MaxMR <= 8
  }
}

// Row packets of a mat-vec tile: 8 hide the FMA latency; without FMA (mul, add and a temporary
// each) 8 accumulators and their temporaries overflow 16 registers, so 4 with split k chains.
constexpr int kVecMR = Ops::fused ? 8 : 4;

template <class W>
FRETHAND_FLATTEN void matmul(const W* w, int rows, int k, const float* x, int ldx, int batch,
                             float* y, int ldy, const float* bias) noexcept {
  const int packets = rows / kLanes;
  // Matrix: NR columns share each weight load.
  constexpr int kMatMR = kLanes >= 16 ? 4 : 3;
  constexpr int kMatNR = kLanes >= 16 ? 6 : 4;
  int j = 0;
  for (; j + kMatNR <= batch; j += kMatNR)
    columns<W, kMatMR, kMatNR>(w, packets, k, x + j * ldx, ldx, y + j * ldy, ldy, bias, nullptr);
  for (; j < batch; ++j)
    columns<W, kVecMR, 1>(w, packets, k, x + j * ldx, ldx, y + j * ldy, ldy, bias, nullptr);
}

template <class W>
FRETHAND_FLATTEN void matvec_sparse(const W* w, int rows, int count, const float* x, const int* nz,
                                    float* y, const float* bias) noexcept {
  columns<W, kVecMR, 1>(w, rows / kLanes, count, x, 0, y, 0, bias, nz);
}

// ---- recurrent cells (nn/gru.hpp, nn/lstm.hpp give the equations) ----

template <bool Fast>
FRETHAND_FLATTEN void gru_step(int hp, const float* gi, const float* gh, const float* h_prev,
                               float* h) noexcept {
  for (int p = 0; p < hp; p += kLanes) {
    const P r = sigmoid<Fast>(Ops::add(Ops::load(gi + p), Ops::load(gh + p)));
    const P z = sigmoid<Fast>(Ops::add(Ops::load(gi + hp + p), Ops::load(gh + hp + p)));
    const P n = tanh<Fast>(Ops::fmadd(r, Ops::load(gh + 2 * hp + p), Ops::load(gi + 2 * hp + p)));
    Ops::store(h + p, Ops::fmadd(z, Ops::sub(Ops::load(h_prev + p), n), n));
  }
}

// acc_rz += W[:, k] v (the first 2 PG packets of column wk), acc_n += the last PG packets.
template <class W, int PG>
EIGEN_ALWAYS_INLINE void gate_column(const W* wk, float v, P (&rz)[2 * PG], P (&n)[PG]) {
  const P vv = Ops::set1(v);
  for (int i = 0; i < 2 * PG; ++i)
    rz[i] = Ops::fmadd(Ops::load_weights(wk + i * kLanes), vv, rz[i]);
  for (int i = 0; i < PG; ++i)
    n[i] = Ops::fmadd(Ops::load_weights(wk + (2 * PG + i) * kLanes), vv, n[i]);
}
template <class W, int PG, int S>
EIGEN_ALWAYS_INLINE void gate_product(const W* w, int k, const float* v, P (&rz)[S][2 * PG],
                                      P (&n)[S][PG]) {
  constexpr int ld = 3 * PG * kLanes;
  int kk = 0;
  for (; kk + S <= k; kk += S)
    for (int s = 0; s < S; ++s) gate_column<W, PG>(w + (kk + s) * ld, v[kk + s], rz[s], n[s]);
  for (; kk < k; ++kk) gate_column<W, PG>(w + kk * ld, v[kk], rz[0], n[0]);
}

// One hand, PG packets per gate: both products and the gates stay in registers (no round trip
// of W x and U h through memory).
template <class W, int PG, bool Fast>
FRETHAND_FLATTEN void gru_fused(const MatrixView<W>& ih, const float* x, const float* gi,
                                const MatrixView<W>& hh, const float* h_prev, float* h) noexcept {
  constexpr int S = kLanes >= 16 && 6 * PG <= 18 ? 2 : 1; // k split where registers allow
  P rz[S][2 * PG], nx[S][PG], nh[S][PG];
  const float* bi = gi ? gi : ih.b;
  for (int i = 0; i < 2 * PG; ++i)
    rz[0][i] = Ops::add(Ops::load(bi + i * kLanes), Ops::load(hh.b + i * kLanes));
  for (int i = 0; i < PG; ++i) {
    nx[0][i] = Ops::load(bi + (2 * PG + i) * kLanes);
    nh[0][i] = Ops::load(hh.b + (2 * PG + i) * kLanes);
  }
  for (int s = 1; s < S; ++s) {
    for (int i = 0; i < 2 * PG; ++i) rz[s][i] = Ops::set1(0.f);
    for (int i = 0; i < PG; ++i) nx[s][i] = nh[s][i] = Ops::set1(0.f);
  }
  if (!gi) gate_product<W, PG, S>(ih.w, ih.k, x, rz, nx);
  if (h_prev) gate_product<W, PG, S>(hh.w, hh.k, h_prev, rz, nh);
  for (int s = 1; s < S; ++s) {
    for (int i = 0; i < 2 * PG; ++i) rz[0][i] = Ops::add(rz[0][i], rz[s][i]);
    for (int i = 0; i < PG; ++i) {
      nx[0][i] = Ops::add(nx[0][i], nx[s][i]);
      nh[0][i] = Ops::add(nh[0][i], nh[s][i]);
    }
  }
  for (int p = 0; p < PG; ++p) {
    const P r = sigmoid<Fast>(rz[0][p]);
    const P z = sigmoid<Fast>(rz[0][PG + p]);
    const P n = tanh<Fast>(Ops::fmadd(r, nh[0][p], nx[0][p]));
    const P prev = h_prev ? Ops::load(h_prev + p * kLanes) : Ops::set1(0.f);
    Ops::store(h + p * kLanes, Ops::fmadd(z, Ops::sub(prev, n), n));
  }
}

template <bool Fast>
FRETHAND_FLATTEN void lstm_step(int hp, const float* gi, const float* gh, float* c,
                                float* h) noexcept {
  for (int p = 0; p < hp; p += kLanes) {
    const P i = sigmoid<Fast>(Ops::add(Ops::load(gi + p), Ops::load(gh + p)));
    const P f = sigmoid<Fast>(Ops::add(Ops::load(gi + hp + p), Ops::load(gh + hp + p)));
    const P g = tanh<Fast>(Ops::add(Ops::load(gi + 2 * hp + p), Ops::load(gh + 2 * hp + p)));
    const P o = sigmoid<Fast>(Ops::add(Ops::load(gi + 3 * hp + p), Ops::load(gh + 3 * hp + p)));
    const P cn = Ops::fmadd(f, Ops::load(c + p), Ops::mul(i, g));
    Ops::store(c + p, cn);
    Ops::store(h + p, Ops::mul(o, tanh<Fast>(cn)));
  }
}

// Independent FMA chains on full registers (24 where there are 32 registers, else 12): the
// core's fp32 FMA throughput with these packets. Returns the flops done; *sink gets a result.
FRETHAND_FLATTEN inline double fma_peak_loop(int reps, float* sink) noexcept {
  constexpr int chains = kLanes >= 16 ? 24 : 12;
  P acc[chains];
  for (int i = 0; i < chains; ++i) acc[i] = Ops::set1(0.001f * static_cast<float>(i));
  const P a = Ops::set1(0.999f), b = Ops::set1(0.0001f);
  for (int r = 0; r < reps; ++r)
    for (int i = 0; i < chains; ++i) acc[i] = Ops::fmadd(acc[i], a, b);
  for (int i = 1; i < chains; ++i) acc[0] = Ops::add(acc[0], acc[i]);
  alignas(64) float out[kLanes];
  Ops::store(out, acc[0]);
  *sink = out[0];
  return 2.0 * kLanes * chains * reps;
}

template <class W> WeightKernels<W> weight_kernels() {
  WeightKernels<W> k{};
  k.matmul = &matmul<W>;
  k.matvec_sparse = &matvec_sparse<W>;
  k.gru_fused[0][0] = &gru_fused<W, 1, false>;
  k.gru_fused[0][1] = &gru_fused<W, 1, true>;
  k.gru_fused[1][0] = &gru_fused<W, 2, false>;
  k.gru_fused[1][1] = &gru_fused<W, 2, true>;
  k.gru_fused[2][0] = &gru_fused<W, 3, false>;
  k.gru_fused[2][1] = &gru_fused<W, 3, true>;
  k.gru_fused[3][0] = &gru_fused<W, 4, false>;
  k.gru_fused[3][1] = &gru_fused<W, 4, true>;
  return k;
}

inline const Kernels& table() {
  static const Kernels k = [] {
    Kernels t{};
    t.isa = Ops::isa;
    t.lanes = kLanes;
    t.f32 = weight_kernels<float>();
    if constexpr (Ops::isa != Isa::portable) {
      t.half_weights = true;
      t.f16 = weight_kernels<std::uint16_t>();
    }
    t.activate = &activate_all;
    t.gru_step[0] = &gru_step<false>;
    t.gru_step[1] = &gru_step<true>;
    t.lstm_step[0] = &lstm_step<false>;
    t.lstm_step[1] = &lstm_step<true>;
    t.fma_peak_loop = &fma_peak_loop;
    return t;
  }();
  return k;
}

} // namespace frethand::nn::FRETHAND_KERNEL_NS
