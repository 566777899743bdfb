#pragma once
// GRU with PyTorch's exact semantics (nn.GRU): gate order r, z, n; reset applied after the
// recurrent product ("reset-after"); b_ih and b_hh kept separate:
//   r = sigmoid(W_ir x + b_ir + W_hr h + b_hr)
//   z = sigmoid(W_iz x + b_iz + W_hz h + b_hz)
//   n = tanh(W_in x + b_in + r * (W_hn h + b_hn))
//   h' = (1 - z) * n + z * h            (computed as n + z * (h - n))
#include "frethand/nn/recurrent.hpp"

namespace frethand::nn {

struct GruCell {
  static constexpr int gates = 3;
  static constexpr bool has_cell_state = false;
  static constexpr bool fusable = true;

  // gi = W_ih x + b_ih, gh = W_hh h + b_hh, each 3 gate blocks of hp rows.
  template <bool Fast>
  FRETHAND_FLATTEN static void step(int hp, const float* gi, const float* gh, const float* h_prev,
                                    float*, float* h) noexcept {
    using namespace simd;
    for (int p = 0; p < hp; p += kLanes) {
      const Packet r = sigmoid<Fast>(padd(pload<Packet>(gi + p), pload<Packet>(gh + p)));
      const Packet z = sigmoid<Fast>(padd(pload<Packet>(gi + hp + p), pload<Packet>(gh + hp + p)));
      const Packet n =
          tanh<Fast>(pmadd(r, pload<Packet>(gh + 2 * hp + p), pload<Packet>(gi + 2 * hp + p)));
      pstore(h + p, pmadd(z, psub(pload<Packet>(h_prev + p), n), n));
    }
  }

  // One hand, PG packets per gate: both products and the gates stay in registers (no round
  // trip of W x and U h through memory). gi: layer 0's hoisted W_ih x + b_ih, or null to
  // compute W_ih x from x here. h_prev null: the first frame (h = 0).
  template <int PG, bool Fast>
  FRETHAND_FLATTEN static void fused(const PackedMatrix& ih, const float* x, const float* gi,
                                     const PackedMatrix& hh, const float* h_prev,
                                     float* h) noexcept {
    using namespace simd;
    constexpr int S = kLanes >= 16 && 6 * PG <= 18 ? 2 : 1; // k split where registers allow
    constexpr int ld = 3 * PG * kLanes;
    Packet rz[S][2 * PG], nx[S][PG], nh[S][PG];
    const float* bi = gi ? gi : ih.b.data();
    for (int i = 0; i < 2 * PG; ++i)
      rz[0][i] = padd(pload<Packet>(bi + i * kLanes), pload<Packet>(hh.b.data() + i * kLanes));
    for (int i = 0; i < PG; ++i) {
      nx[0][i] = pload<Packet>(bi + (2 * PG + i) * kLanes);
      nh[0][i] = pload<Packet>(hh.b.data() + (2 * PG + i) * kLanes);
    }
    for (int s = 1; s < S; ++s) {
      for (Packet& a : rz[s]) a = pset1<Packet>(0.f);
      for (int i = 0; i < PG; ++i) nx[s][i] = nh[s][i] = pset1<Packet>(0.f);
    }
    // acc_rz += W[:, k] v (first 2 PG packets), acc_n += W[:, k] v (last PG packets)
    auto product = [](const float* w, int k, const float* v, Packet(&arz)[S][2 * PG],
                      Packet(&an)[S][PG]) {
      auto one = [&](int kk, int s) {
        const Packet vv = pset1<Packet>(v[kk]);
        const float* wk = w + kk * ld;
        for (int i = 0; i < 2 * PG; ++i)
          arz[s][i] = pmadd(pload<Packet>(wk + i * kLanes), vv, arz[s][i]);
        for (int i = 0; i < PG; ++i)
          an[s][i] = pmadd(pload<Packet>(wk + (2 * PG + i) * kLanes), vv, an[s][i]);
      };
      int kk = 0;
      for (; kk + S <= k; kk += S)
        for (int s = 0; s < S; ++s) one(kk + s, s);
      for (; kk < k; ++kk) one(kk, 0);
    };
    if (!gi) product(ih.w.data(), ih.k, x, rz, nx);
    if (h_prev) product(hh.w.data(), hh.k, h_prev, rz, nh);
    for (int s = 1; s < S; ++s) {
      for (int i = 0; i < 2 * PG; ++i) rz[0][i] = padd(rz[0][i], rz[s][i]);
      for (int i = 0; i < PG; ++i) {
        nx[0][i] = padd(nx[0][i], nx[s][i]);
        nh[0][i] = padd(nh[0][i], nh[s][i]);
      }
    }
    for (int p = 0; p < PG; ++p) {
      const Packet r = sigmoid<Fast>(rz[0][p]);
      const Packet z = sigmoid<Fast>(rz[0][PG + p]);
      const Packet n = tanh<Fast>(pmadd(r, nh[0][p], nx[0][p]));
      const Packet prev = h_prev ? pload<Packet>(h_prev + p * kLanes) : pset1<Packet>(0.f);
      pstore(h + p * kLanes, pmadd(z, psub(prev, n), n));
    }
  }
};

using Gru = RecurrentStack<GruCell>;

} // namespace frethand::nn
