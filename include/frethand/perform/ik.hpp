// Two-bone finger IK (paper §5.5 uses Unity's two-bone IK over MCP-PIP-tip; this is ours).
//
// For one finger (index..little) and a fingertip target, solve the MCP abduction and flexion and
// the PIP flexion; the MCP twist is kept, and DIP = dip_per_pip * PIP (HandSkeleton). With DIP
// coupled, the finger beyond the MCP is a planar chain whose MCP-to-tip distance r(PIP) falls
// monotonically as PIP flexes, so:
//   1. PIP from r(PIP) = |target - MCP| (bisection, bounded iterations),
//   2. MCP abduction and flexion in closed form to point the chain at the target.
// When the target is out of reach or the closed form breaks a joint limit, a bounded,
// box-projected Levenberg-Marquardt search returns the closest reachable tip and reached=false.
#pragma once

#include <frethand/core/hand.hpp>

#include <algorithm>
#include <cmath>

namespace frethand {

struct FingerIkResult {
  Vec3 mcp_euler{0.0}; // twist (kept), abduction, flexion
  double pip = 0;
  double dip = 0;
  Vec3 tip{0.0};    // achieved pad centre, in the frame the target was given in
  double error = 0; // |tip - target|, metres
  bool reached = false;
};

namespace detail {

// Planar finger beyond the MCP: tip in the MCP frame (z = 0 plane) for a PIP angle, and its
// derivative by the PIP angle if asked (DIP = dip_per_pip * PIP moves with it).
inline Vec3 planar_tip(const HandSkeleton& s, int finger, double pip, Vec3* d_pip = nullptr) {
  const auto& len = s.bone[finger];
  const double k = 1.0 + s.dip_per_pip;
  const auto [s1, c1] = portable::sincos(pip);
  const auto [s2, c2] = portable::sincos(k * pip);
  if (d_pip) *d_pip = Vec3(-len[1] * s1 - len[2] * k * s2, len[1] * c1 + len[2] * k * c2, 0.0);
  return Vec3(len[0] + len[1] * c1 + len[2] * c2, len[1] * s1 + len[2] * s2, 0.0);
}

struct FingerBox {
  double lo[3], hi[3]; // abduction, flexion, pip
};

inline FingerBox finger_box(const HandSkeleton& s, const JointLimits& l, int finger) {
  const int m = pose_index::mcp(finger);
  FingerBox b{{l.lower[m + 1], l.lower[m + 2], l.lower[pose_index::pip(finger)]},
              {l.upper[m + 1], l.upper[m + 2], l.upper[pose_index::pip(finger)]}};
  // DIP = k * PIP must respect the DIP limits too.
  const int d = pose_index::dip(finger);
  if (s.dip_per_pip > 0) {
    b.lo[2] = std::max(b.lo[2], l.lower[d] / s.dip_per_pip);
    b.hi[2] = std::min(b.hi[2], l.upper[d] / s.dip_per_pip);
  }
  return b;
}

// Tip relative to the MCP (in the hand frame) for the three free angles (abduction, flexion,
// PIP) under the kept twist rotation Rx(twist); with `jac`, also d tip / d q (columns). The
// chain is Rx Ry(ab) Rz(fl) planar(pip), and d/dθ R_axis(θ) v = e_axis x (R_axis(θ) v).
inline Vec3 tip_from_angles(const HandSkeleton& s, int finger, const Mat3& twist_rotation,
                            const double q[3], Mat3* jac = nullptr) {
  const Mat3 ry = axis_rotation(1, q[0]), rz = axis_rotation(2, q[1]);
  Vec3 d_pip;
  const Vec3 w = rz * planar_tip(s, finger, q[2], jac ? &d_pip : nullptr);
  const Vec3 v = ry * w;
  if (jac) {
    (*jac)[0] = twist_rotation * glm::cross(Vec3(0, 1, 0), v);
    (*jac)[1] = twist_rotation * (ry * glm::cross(Vec3(0, 0, 1), w));
    (*jac)[2] = twist_rotation * (ry * (rz * d_pip));
  }
  return twist_rotation * v;
}

} // namespace detail

// A finger's latest solution (abduction, flexion, PIP), kept by a caller that solves the same
// finger for the same goal frame after frame (IkRefiner): the target moves little between two
// solves, so the local search's fallback starts from this solution alone instead of three seeds,
// and converges in a few steps. solve_finger_ik_hand writes every solution back into it.
struct IkWarmStart {
  bool valid = false;
  double q[3] = {0.0, 0.0, 0.0};
};

// target: the fingertip (pad centre) target in the HAND frame. twist: the MCP twist to keep.
// IkSearch::closest finds the closest reachable point when the target is out of reach;
// IkSearch::closed_form stops at the clamped closed form (much cheaper, for cost functions that
// only need to know how far off a target is); IkSearch::local refines the closed form and the
// finger's current angles `start` (abduction, flexion, PIP) without the global grid: the nearest
// local optimum, which also keeps a frame-to-frame refinement in one basin (no jumps); with a
// valid `warm` start it refines that one instead of the closed form and `start`.
enum class IkSearch { closest, closed_form, local };

inline FingerIkResult solve_finger_ik_hand(const HandSkeleton& s, const JointLimits& limits,
                                           int finger, const Vec3& target, double twist,
                                           double tolerance = 1e-4,
                                           IkSearch search = IkSearch::closest,
                                           const double* start = nullptr,
                                           IkWarmStart* warm = nullptr) {
  using detail::FingerBox;
  const FingerBox box = detail::finger_box(s, limits, finger);
  const Vec3 mcp = s.mcp_offset[finger - 1];
  const Vec3 u0 = target - mcp;
  // Undo the kept twist: R = Rx(t) Ry(ab) Rz(fl), so Ry Rz tip = Rx(t)^T u0.
  const Vec3 u = glm::transpose(axis_rotation(0, twist)) * u0;
  const double dist = glm::length(u);

  // 1. PIP from the distance, clamped to the reachable distance range.
  const auto reach = [&](double pip) { return glm::length(detail::planar_tip(s, finger, pip)); };
  double lo = box.lo[2], hi = box.hi[2];
  double pip;
  if (dist >= reach(lo)) {
    pip = lo;
  } else if (dist <= reach(hi)) {
    pip = hi;
  } else {
    // Safeguarded Newton on r(pip) - dist inside the bracket [lo, hi] (r falls as pip grows).
    pip = 0.5 * (lo + hi);
    for (int it = 0; it < 40; ++it) {
      Vec3 dv;
      const Vec3 v = detail::planar_tip(s, finger, pip, &dv);
      const double r = glm::length(v);
      const double f = r - dist;
      if (std::abs(f) < 1e-12) break;
      (f > 0 ? lo : hi) = pip;
      const double slope = glm::dot(v, dv) / r;
      const double newton = slope < 0 ? pip - f / slope : lo - 1.0;
      pip = (newton > lo && newton < hi) ? newton : 0.5 * (lo + hi);
      if (hi - lo < 1e-13) break;
    }
  }

  // 2. Closed-form MCP: Ry(ab) Rz(fl) (r cos phi, r sin phi, 0) = u. Two branches reach the
  //    same point (ab, theta) and (ab + pi, pi - theta), theta = fl + phi; keep the one that
  //    breaks no limit (or breaks them least).
  const Vec3 planar = detail::planar_tip(s, finger, pip);
  const double phi = portable::atan2(planar.y, planar.x);
  const double horizontal = std::sqrt(u.x * u.x + u.z * u.z);
  const Mat3 twist_rotation = axis_rotation(0, twist);
  const auto residual = [&](const double a[3], Mat3* jac = nullptr) {
    return detail::tip_from_angles(s, finger, twist_rotation, a, jac) - u0;
  };
  // Box-projected Levenberg-Marquardt from q (bounded iterations, analytic Jacobian); returns
  // the squared error.
  const auto refine = [&](double q[3]) {
    Mat3 jac; // columns: d tip / d q_i at q
    Vec3 r0 = residual(q, &jac);
    double err2 = glm::dot(r0, r0);
    double lambda = 1e-3;
    for (int it = 0; it < 50 && err2 > 1e-16; ++it) {
      Mat3 jtj = glm::transpose(jac) * jac;
      Vec3 jtr = glm::transpose(jac) * r0;
      // Variables held at a bound by the descent direction are frozen for this step.
      for (int i = 0; i < 3; ++i) {
        const bool at_lo = q[i] <= box.lo[i] && jtr[i] > 0;
        const bool at_hi = q[i] >= box.hi[i] && jtr[i] < 0;
        if (!(at_lo || at_hi)) continue;
        for (int k = 0; k < 3; ++k) jtj[i][k] = jtj[k][i] = 0.0;
        jtj[i][i] = 1.0;
        jtr[i] = 0.0;
      }
      bool improved = false;
      double moved = 0; // largest angle change of the accepted step, rad
      for (int tries = 0; tries < 8 && !improved; ++tries) {
        Mat3 damped = jtj;
        for (int i = 0; i < 3; ++i) damped[i][i] += lambda * (1.0 + jtj[i][i]);
        const Vec3 step = -(glm::inverse(damped) * jtr);
        double qn[3];
        for (int i = 0; i < 3; ++i) qn[i] = std::clamp(q[i] + step[i], box.lo[i], box.hi[i]);
        Mat3 jn;
        const Vec3 rn = residual(qn, &jn);
        if (glm::dot(rn, rn) < err2) {
          // Damping from the gain ratio (actual / linear-model reduction): far from a zero
          // residual the Gauss-Newton model overshoots, and a fixed decrease would oscillate.
          const Vec3 linear = r0 + jac * Vec3(qn[0] - q[0], qn[1] - q[1], qn[2] - q[2]);
          const double predicted = err2 - glm::dot(linear, linear);
          const double gain = predicted > 0 ? (err2 - glm::dot(rn, rn)) / predicted : 0.0;
          lambda = gain > 0.75 ? std::max(lambda * 0.3, 1e-9) : gain < 0.25 ? lambda * 2 : lambda;
          jac = jn;
          moved =
              std::max({std::abs(qn[0] - q[0]), std::abs(qn[1] - q[1]), std::abs(qn[2] - q[2])});
          std::copy(qn, qn + 3, q);
          r0 = rn;
          err2 = glm::dot(rn, rn);
          improved = true;
        } else {
          lambda *= 10.0;
        }
      }
      // Converged: no better point, or the step moved the tip by well under a micrometre (0.1 urad
      // moves it by 10 nm; a tighter bound costs a fifth more iterations for nothing visible).
      if (!improved || moved < 1e-7) break;
    }
    return err2;
  };

  // Seeds: both closed-form branches, clamped to the limits.
  constexpr int max_seeds = 5;
  double seed[max_seeds][3];
  double seed_err2[max_seeds];
  int seeds = 0;
  for (int branch = 0; branch < 2; ++branch) {
    const double sign = branch == 0 ? 1.0 : -1.0;
    double* c = seed[seeds];
    c[0] = std::remainder(portable::atan2(-sign * u.z, sign * u.x), 2.0 * kPi);
    c[1] = std::remainder(portable::atan2(u.y, sign * horizontal) - phi, 2.0 * kPi);
    c[2] = pip;
    for (int i = 0; i < 3; ++i) c[i] = std::clamp(c[i], box.lo[i], box.hi[i]);
    const Vec3 rc = residual(c);
    seed_err2[seeds++] = glm::dot(rc, rc);
  }
  int best = seed_err2[0] <= seed_err2[1] ? 0 : 1;

  // 3. Closest reachable point under the limits. The problem is not convex: add the three best
  //    cells of a coarse grid over the limit box as seeds (or, local, the start angles), refine
  //    every seed, keep the best.
  // A warm start leaves the closed-form seeds unrefined: they stay candidates as they are.
  const bool warm_started = search == IkSearch::local && warm && warm->valid;
  const int first_refined = warm_started ? seeds : 0;
  const double* local_start = warm_started ? warm->q : start;
  if (search == IkSearch::local && local_start && seed_err2[best] > tolerance * tolerance) {
    double* c = seed[seeds];
    for (int i = 0; i < 3; ++i) c[i] = std::clamp(local_start[i], box.lo[i], box.hi[i]);
    ++seeds;
  }
  if (search == IkSearch::closest && seed_err2[best] > tolerance * tolerance) {
    // Slots 2..4 hold the three best grid cells, sorted.
    for (; seeds < max_seeds; ++seeds) seed_err2[seeds] = 1e300;
    // The grid's tips, built up axis by axis (R = Rx(twist) Ry(ab) Rz(fl)): a few dozen
    // sin/cos instead of a few thousand.
    constexpr int grid = 6;
    double g[3][grid];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < grid; ++k) g[i][k] = box.lo[i] + (box.hi[i] - box.lo[i]) * k / (grid - 1);
    Vec3 bent[grid][grid]; // [fl][pip]: Rz(fl) * planar(pip)
    for (int c = 0; c < grid; ++c) {
      const Vec3 planar_c = detail::planar_tip(s, finger, g[2][c]);
      for (int b = 0; b < grid; ++b) bent[b][c] = axis_rotation(2, g[1][b]) * planar_c;
    }
    for (int a = 0; a < grid; ++a) {
      const Mat3 r = twist_rotation * axis_rotation(1, g[0][a]);
      for (int b = 0; b < grid; ++b)
        for (int c = 0; c < grid; ++c) {
          const Vec3 rg = r * bent[b][c] - u0;
          const double e2 = glm::dot(rg, rg);
          if (e2 >= seed_err2[max_seeds - 1]) continue;
          seed[max_seeds - 1][0] = g[0][a];
          seed[max_seeds - 1][1] = g[1][b];
          seed[max_seeds - 1][2] = g[2][c];
          seed_err2[max_seeds - 1] = e2;
          for (int k = max_seeds - 1; k > 2 && seed_err2[k] < seed_err2[k - 1]; --k) {
            std::swap(seed_err2[k], seed_err2[k - 1]);
            std::swap(seed[k], seed[k - 1]);
          }
        }
    }
  }
  if (search != IkSearch::closed_form && seed_err2[best] > tolerance * tolerance) {
    for (int k = first_refined; k < seeds; ++k) seed_err2[k] = refine(seed[k]);
    for (int k = 0; k < seeds; ++k)
      if (seed_err2[k] < seed_err2[best]) best = k;
  }
  const double* q = seed[best];
  const double err2 = seed_err2[best];
  if (warm) {
    std::copy(q, q + 3, warm->q);
    warm->valid = true;
  }

  FingerIkResult res;
  res.mcp_euler = Vec3(twist, q[0], q[1]);
  res.pip = q[2];
  res.dip = q[2] * s.dip_per_pip;
  res.tip = mcp + detail::tip_from_angles(s, finger, twist_rotation, q);
  res.error = std::sqrt(err2);
  res.reached = res.error <= tolerance;
  return res;
}

// The wrist's frame in the fretboard frame: position and rotation of a pose's hand frame. Callers
// that solve or test several fingers of one pose compute it once (its rotation costs six sines
// and cosines).
struct WristFrame {
  Vec3 position{0.0};
  Mat3 rotation{1.0};
};
inline WristFrame wrist_frame(const Pose& p) {
  return {wrist_position(p), euler_to_matrix(euler_at(p, pose_index::wrist_rotation))};
}

// Pose-level IK: target in the FRETBOARD frame; writes the finger's MCP, PIP and DIP into pose,
// whose wrist is at `wrist` (wrist_frame(pose)).
inline FingerIkResult solve_finger_ik(const HandSkeleton& s, const JointLimits& limits,
                                      const WristFrame& wrist, Pose& pose, int finger,
                                      const Vec3& target, double tolerance = 1e-4,
                                      IkSearch search = IkSearch::closest,
                                      IkWarmStart* warm = nullptr) {
  const Mat3& wrist_rot = wrist.rotation;
  const Vec3& wrist_pos = wrist.position;
  const Vec3 local_target = glm::transpose(wrist_rot) * (target - wrist_pos);
  const int m = pose_index::mcp(finger);
  const double start[3] = {pose[m + 1], pose[m + 2], pose[pose_index::pip(finger)]};
  FingerIkResult r = solve_finger_ik_hand(s, limits, finger, local_target, pose[m + 0], tolerance,
                                          search, start, warm);
  pose[m + 1] = r.mcp_euler.y;
  pose[m + 2] = r.mcp_euler.z;
  pose[pose_index::pip(finger)] = r.pip;
  pose[pose_index::dip(finger)] = r.dip;
  r.tip = wrist_pos + wrist_rot * r.tip;
  return r;
}
inline FingerIkResult solve_finger_ik(const HandSkeleton& s, const JointLimits& limits, Pose& pose,
                                      int finger, const Vec3& target, double tolerance = 1e-4,
                                      IkSearch search = IkSearch::closest) {
  return solve_finger_ik(s, limits, wrist_frame(pose), pose, finger, target, tolerance, search);
}

} // namespace frethand
