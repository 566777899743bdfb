// Rotations: Euler angles <-> quaternion <-> matrix, one order for the whole project.
//
// The pose vector stores rotations as Euler angles in radians (paper §5.1: quaternions are
// converted to Euler angles before entering the network). frethand uses ONE order everywhere:
//
//   intrinsic X-Y-Z:  R(a, b, c) = Rx(a) * Ry(b) * Rz(c)
//
// i.e. rotate about the joint's x axis by a, then about the new y by b, then about the new z by c
// (scipy: Rotation.from_euler("XYZ", [a, b, c])). For finger joints z is the flexion axis
// (paper Table 2 limits PIP/DIP about Z), so a single-axis flexion is (0, 0, c).
//
// Gimbal lock (|b| = pi/2): only a + c (b > 0) or a - c (b < 0) is defined; like scipy we return
// c = 0 and fold the whole rotation into a.
//
// The trigonometry is portable_math.hpp's, which computes the same bits on every platform.
#pragma once

#include <frethand/core/portable_math.hpp>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

namespace frethand {

constexpr double kPi = 3.14159265358979323846;

using Vec3 = glm::dvec3;
using Quat = glm::dquat; // glm stores (w, x, y, z); constructor order is Quat(w, x, y, z)
using Mat3 = glm::dmat3; // column-major: m[col][row]

inline Quat quat_from_axis_angle(const Vec3& unit_axis, double angle) {
  const portable::SinCos h = portable::sincos(0.5 * angle);
  return Quat(h.cos, unit_axis.x * h.sin, unit_axis.y * h.sin, unit_axis.z * h.sin);
}

inline Quat euler_to_quat(const Vec3& euler) {
  const Quat qx = quat_from_axis_angle(Vec3(1, 0, 0), euler.x);
  const Quat qy = quat_from_axis_angle(Vec3(0, 1, 0), euler.y);
  const Quat qz = quat_from_axis_angle(Vec3(0, 0, 1), euler.z);
  return qx * qy * qz;
}

inline Mat3 euler_to_matrix(const Vec3& euler) {
  const auto [sa, ca] = portable::sincos(euler.x);
  const auto [sb, cb] = portable::sincos(euler.y);
  const auto [sc, cc] = portable::sincos(euler.z);
  Mat3 m;
  // Rows of Rx*Ry*Rz written out; m[col][row].
  m[0][0] = cb * cc;
  m[1][0] = -cb * sc;
  m[2][0] = sb;
  m[0][1] = ca * sc + sa * sb * cc;
  m[1][1] = ca * cc - sa * sb * sc;
  m[2][1] = -sa * cb;
  m[0][2] = sa * sc - ca * sb * cc;
  m[1][2] = sa * cc + ca * sb * sc;
  m[2][2] = ca * cb;
  return m;
}

inline Mat3 quat_to_matrix(const Quat& q) { return glm::mat3_cast(glm::normalize(q)); }

inline Quat matrix_to_quat(const Mat3& m) { return glm::normalize(glm::quat_cast(m)); }

// Inverse of euler_to_matrix for a proper rotation matrix. Angles: a, c in (-pi, pi],
// b in [-pi/2, pi/2].
inline Vec3 matrix_to_euler(const Mat3& m) {
  // b from its sine (row 0, column 2) and its cosine (the length of the rest of row 0): unlike
  // asin of the sine alone, exact to rounding also next to +-pi/2, where asin's slope is
  // unbounded.
  const double cos_b = std::sqrt(m[1][0] * m[1][0] + m[0][0] * m[0][0]);
  const double b = portable::atan2(std::clamp(m[2][0], -1.0, 1.0), cos_b);
  // Below this |cos b| the (a, c) split is numerically meaningless; scipy uses a similar cut.
  constexpr double gimbal_epsilon = 1e-7;
  if (cos_b < gimbal_epsilon) {
    // c := 0, then row 1 = (sa sb, ca, -sa cb) and row 2 = (-ca sb, sa, ca cb).
    return Vec3(portable::atan2(m[1][2], m[1][1]), b, 0.0);
  }
  const double a = portable::atan2(-m[2][1], m[2][2]);
  const double c = portable::atan2(-m[1][0], m[0][0]);
  return Vec3(a, b, c);
}

inline Vec3 quat_to_euler(const Quat& q) { return matrix_to_euler(quat_to_matrix(q)); }

// Rotate v by the rotation whose Euler angles are `euler`.
inline Vec3 rotate_euler(const Vec3& euler, const Vec3& v) { return euler_to_matrix(euler) * v; }

// Rotation about one principal axis (0 = x, 1 = y, 2 = z), as used by the 1-DOF finger joints.
inline Mat3 axis_rotation(int axis, double angle) {
  // Equal to euler_to_matrix with the other two angles 0, with one sin/cos instead of three.
  const auto [s, c] = portable::sincos(angle);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3; // R e_i = c e_i + s e_j, R e_j = c e_j - s e_i
  Mat3 m(1.0);
  m[i][i] = c;
  m[i][j] = s;
  m[j][i] = -s;
  m[j][j] = c;
  return m;
}

} // namespace frethand
