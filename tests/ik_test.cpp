// Two-bone finger IK: reachable targets are hit, unreachable ones give the closest point.
#include <frethand/perform/ik.hpp>

#include "table2.hpp"

#include <doctest/doctest.h>

#include <random>

using namespace frethand;

namespace {

struct Sampler {
  std::mt19937 rng{1234};
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
};

// The fingertip of a hand-frame IK result by hand.hpp's forward kinematics of the finger (not
// the solver's own chain), and its distance to the target.
double fk_error(const HandSkeleton& s, int finger, const FingerIkResult& res, const Vec3& target) {
  return glm::length(finger_chain(s, finger, res.mcp_euler, res.pip, res.dip).position[3] - target);
}

// Finger angles a hand-frame result must keep: Table 2's ranges (table2.hpp), the twist it was
// given, DIP coupled to PIP. Returns how many of these fail.
int broken_angles(const HandSkeleton& s, int finger, const FingerIkResult& res, double twist) {
  const int m = 11 + 5 * (finger - 1); // the finger's MCP in the pose layout of hand.hpp
  const auto outside = [](double v, int i) {
    return !(v >= table2::range(i).lower - 1e-12 && v <= table2::range(i).upper + 1e-12);
  };
  return (res.mcp_euler.x != twist) + outside(res.mcp_euler.y, m + 1) +
         outside(res.mcp_euler.z, m + 2) + outside(res.pip, m + 3) + outside(res.dip, m + 4) +
         !(std::abs(res.dip - res.pip * s.dip_per_pip) <= 1e-15);
}

} // namespace

TEST_CASE("10,000 random reachable targets are hit within 1e-8 mm with limits respected") {
  const HandSkeleton s = HandSkeleton::from_hand_length();
  const JointLimits l = table2_limits();
  Sampler r;
  double worst = 0;
  int hit = 0, flag_disagrees = 0, violations = 0, others_moved = 0;
  for (int n = 0; n < 10000; ++n) {
    const int finger = 1 + n % 4;
    Pose truth = rest_pose();
    for (int i = 0; i < 6; ++i) truth[i] = r.uniform(-1.0, 1.0) * (i < 3 ? 0.05 : 3.0);
    const int m = pose_index::mcp(finger);
    for (int i = 0; i < 3; ++i) truth[m + i] = r.uniform(l.lower[m + i], l.upper[m + i]);
    const double pip_hi = std::min(l.upper[pose_index::pip(finger)],
                                   l.upper[pose_index::dip(finger)] / s.dip_per_pip);
    truth[pose_index::pip(finger)] = r.uniform(0.0, pip_hi);
    truth[pose_index::dip(finger)] = truth[pose_index::pip(finger)] * s.dip_per_pip;
    const Vec3 target = forward_kinematics(s, truth).position[fingertip_joint(finger)];

    Pose solved = truth;
    for (int i = 1; i < 3; ++i) solved[m + i] = 0.0; // start from a different pose
    solved[pose_index::pip(finger)] = solved[pose_index::dip(finger)] = 0.0;
    const Pose before = solved;
    const FingerIkResult res = solve_finger_ik(s, l, solved, finger, target);
    // Whether the target was hit, from the whole hand's FK of the pose the solver wrote.
    const Vec3 tip = forward_kinematics(s, solved).position[fingertip_joint(finger)];
    const double error = glm::length(tip - target);
    worst = std::max(worst, error);
    hit += error <= 1e-4; // the solver's default tolerance
    flag_disagrees += res.reached != (error <= 1e-4);
    violations += table2::violations(solved);
    // Only this finger's abduction, flexion, PIP and DIP may change.
    for (int i = 0; i < kPoseSize; ++i)
      others_moved += solved[i] != before[i] && i != m + 1 && i != m + 2 &&
                      i != pose_index::pip(finger) && i != pose_index::dip(finger);
    CHECK(glm::length(res.tip - tip) < 1e-9); // the reported tip is the FK tip
  }
  MESSAGE("IK reachable: max error " << worst * 1000 << " mm, " << hit << "/10000 within 0.1 mm");
  CHECK(hit == 10000);
  CHECK(flag_disagrees == 0);
  // The distance equation is solved to 1e-12 m (ik.hpp): 1e-11 m leaves a factor 10 for rounding.
  CHECK(worst < 1e-11);
  CHECK(violations == 0);
  CHECK(others_moved == 0);
}

TEST_CASE("unreachable targets return the closest reachable point and reached = false") {
  const HandSkeleton s = HandSkeleton::from_hand_length();
  const JointLimits l = table2_limits();
  Sampler r;
  double worst_gap = 0;
  int unreached = 0;
  for (int n = 0; n < 200; ++n) {
    const int finger = 1 + n % 4;
    const int m = 11 + 5 * (finger - 1); // the finger's MCP in the pose layout of hand.hpp
    const Vec3 mcp = s.mcp_offset[finger - 1];
    // Targets far away, too close, or behind the hand (needs more than the limits allow).
    const Vec3 dir = glm::normalize(Vec3(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1)));
    const double dist =
        (n % 3 == 0) ? r.uniform(0.12, 0.3) : (n % 3 == 1 ? r.uniform(0.0, 0.02) : 0.07);
    const Vec3 target = mcp + dir * dist;
    const FingerIkResult res = solve_finger_ik_hand(s, l, finger, target, 0.0);
    // How far off the result is, by FK of the angles it returned.
    const double error = fk_error(s, finger, res, target);
    CHECK(std::abs(res.error - error) <= 1e-12);

    // Brute force over the reachable set (twist kept at 0) for the true closest distance: a grid
    // over Table 2's abduction, flexion and PIP ranges (PIP also bounded by DIP's, through the
    // coupling), the tip by hand.hpp's FK of the finger.
    const table2::Range ab = table2::range(m + 1), fl = table2::range(m + 2);
    const double pip_hi =
        std::min(table2::range(m + 3).upper, table2::range(m + 4).upper / s.dip_per_pip);
    const int steps = 40;
    Vec3 bent[steps + 1]; // the tip relative to the knuckle, straight MCP, per PIP grid value
    for (int c = 0; c <= steps; ++c) {
      const double pip = pip_hi * c / steps;
      bent[c] = finger_chain(s, finger, Vec3(0.0), pip, pip * s.dip_per_pip).position[3] - mcp;
    }
    double best = 1e9;
    for (int a = 0; a <= steps; ++a)
      for (int b = 0; b <= steps; ++b) {
        const Mat3 rot = euler_to_matrix(Vec3(0.0, ab.lower + (ab.upper - ab.lower) * a / steps,
                                              fl.lower + (fl.upper - fl.lower) * b / steps));
        for (int c = 0; c <= steps; ++c)
          best = std::min(best, glm::length(mcp + rot * bent[c] - target));
      }
    CHECK(error <= best + 3e-10);
    CHECK(res.reached == (error <= 1e-4));
    if (n % 3 != 2) { // beyond the finger's length, or closer to the knuckle than it can curl
      CHECK(error > 1e-4);
      CHECK_FALSE(res.reached);
      ++unreached;
    }
    worst_gap = std::max(worst_gap, error - best);
    CHECK(broken_angles(s, finger, res, 0.0) == 0);
  }
  MESSAGE("IK unreachable: " << unreached << " targets out of reach; result minus brute-force "
                             << "closest distance at most " << worst_gap * 1000 << " mm");
  CHECK(unreached > 100);
  CHECK(worst_gap <= 3e-10); // 3e-7 mm
}

TEST_CASE("the finger chain's analytic Jacobian matches central differences of the FK formula") {
  const HandSkeleton s = HandSkeleton::from_hand_length();
  const JointLimits l = table2_limits();
  Sampler r;
  double worst = 0;
  for (int n = 0; n < 400; ++n) {
    const int finger = 1 + n % 4;
    const detail::FingerBox box = detail::finger_box(s, l, finger);
    const double twist = r.uniform(-0.3, 0.3);
    const Mat3 rx = axis_rotation(0, twist);
    double q[3];
    for (int i = 0; i < 3; ++i) q[i] = r.uniform(box.lo[i], box.hi[i]);
    Mat3 jac;
    const Vec3 tip = detail::tip_from_angles(s, finger, rx, q, &jac);
    // The oracle: the pose convention's rotation (euler_to_matrix) times the planar chain.
    const auto fk = [&](const double a[3]) {
      return euler_to_matrix(Vec3(twist, a[0], a[1])) * detail::planar_tip(s, finger, a[2]);
    };
    CHECK(glm::length(tip - fk(q)) < 1e-15);
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-6;
      double qp[3] = {q[0], q[1], q[2]}, qm[3] = {q[0], q[1], q[2]};
      qp[i] += h, qm[i] -= h;
      const Vec3 numeric = (fk(qp) - fk(qm)) / (2 * h);
      worst = std::max(worst, glm::length(jac[i] - numeric));
    }
  }
  MESSAGE("Jacobian vs central differences: max error " << worst << " m/rad");
  CHECK(worst < 1e-9);
}

TEST_CASE("local search: never worse than the closed form, keeps the basin it starts in") {
  const HandSkeleton s = HandSkeleton::from_hand_length();
  const JointLimits l = table2_limits();
  Sampler r;
  for (int n = 0; n < 300; ++n) {
    const int finger = 1 + n % 4;
    const Vec3 mcp = s.mcp_offset[finger - 1];
    const Vec3 dir = glm::normalize(Vec3(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1)));
    const Vec3 target = mcp + dir * r.uniform(0.0, 0.2);
    const FingerIkResult closed =
        solve_finger_ik_hand(s, l, finger, target, 0.0, 1e-4, IkSearch::closed_form);
    const FingerIkResult global = solve_finger_ik_hand(s, l, finger, target, 0.0);
    const double start[3] = {global.mcp_euler.y, global.mcp_euler.z, global.pip};
    const FingerIkResult local =
        solve_finger_ik_hand(s, l, finger, target, 0.0, 1e-4, IkSearch::local, start);
    // Errors by FK of the returned angles, not the solver's own.
    const double e_closed = fk_error(s, finger, closed, target);
    const double e_global = fk_error(s, finger, global, target);
    const double e_local = fk_error(s, finger, local, target);
    CHECK(e_local <= e_closed + 1e-12);
    CHECK(e_local <= e_global + 1e-9); // started at the global optimum: stays there
    CHECK(local.reached == (e_local <= 1e-4));
    CHECK(broken_angles(s, finger, local, 0.0) == 0);
  }
}

TEST_CASE(
    "warm start: a target moving frame by frame out of reach, solved from the last solution") {
  const HandSkeleton s = HandSkeleton::from_hand_length();
  const JointLimits l = table2_limits();
  Sampler r;
  int paths_out_of_reach = 0, steps = 0, same_optimum = 0;
  double worst_gain = 0; // how much worse warm is than the three-seed local search, m
  for (int n = 0; n < 200; ++n) {
    const int finger = 1 + n % 4;
    const Vec3 mcp = s.mcp_offset[finger - 1];
    // A path of 30 frames, up to 0.5 mm a frame, starting beyond the finger's reach.
    Vec3 target =
        mcp + glm::normalize(Vec3(r.uniform(0.5, 1), r.uniform(-1, 1), r.uniform(-1, 1))) *
                  r.uniform(0.09, 0.14);
    const Vec3 velocity(r.uniform(-5e-4, 5e-4), r.uniform(-5e-4, 5e-4), r.uniform(-5e-4, 5e-4));
    IkWarmStart warm;
    double start[3] = {0.0, 0.3, 0.3};
    bool unreached = false;
    for (int k = 0; k < 30; ++k, target += velocity) {
      const FingerIkResult closed =
          solve_finger_ik_hand(s, l, finger, target, 0.0, 1e-4, IkSearch::closed_form);
      const FingerIkResult cold =
          solve_finger_ik_hand(s, l, finger, target, 0.0, 1e-4, IkSearch::local, start);
      const FingerIkResult hot =
          solve_finger_ik_hand(s, l, finger, target, 0.0, 1e-4, IkSearch::local, start, &warm);
      REQUIRE(warm.valid);
      CHECK(warm.q[0] == hot.mcp_euler.y);
      CHECK(warm.q[2] == hot.pip);
      const double e_hot = fk_error(s, finger, hot, target);
      CHECK(e_hot <= fk_error(s, finger, closed, target) + 1e-12);
      CHECK(hot.reached == (e_hot <= 1e-4));
      CHECK(broken_angles(s, finger, hot, 0.0) == 0);
      const double gain = e_hot - fk_error(s, finger, cold, target);
      worst_gain = std::max(worst_gain, gain);
      same_optimum += gain <= 1e-6;
      unreached |= !hot.reached;
      ++steps;
      start[0] = hot.mcp_euler.y, start[1] = hot.mcp_euler.z, start[2] = hot.pip;
    }
    paths_out_of_reach += unreached;
  }
  MESSAGE("warm start: " << same_optimum << " of " << steps << " solves within 1 um of the "
                         << "three-seed local search; worst " << worst_gain * 1000 << " mm");
  CHECK(paths_out_of_reach > 100);
  CHECK(same_optimum >= 0.98 * steps);
}
