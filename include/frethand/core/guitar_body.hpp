// The guitar past the neck, in the fretboard frame of docs/architecture.md §3 (z from the nut
// towards the bridge, x across from string 1, y up from the fretboard surface): the strings from
// the nut to the bridge saddles, the body outline, the bridge and the picking zone between the
// end of the fretboard and the bridge. The picking hand (picking_hand.hpp) plays here and the
// pluck metric (eval/pluck.hpp) measures against it; the glTF exporter draws the same outline.
//
// Strings run straight from the nut (z = 0) to the saddles (z = scale length) with the taper of
// Fretboard::string_x, their tops at Fretboard::string_height above the board's plane all along
// (the board's plane continues over the body). Body sizes are fractions of the scale length, a
// solid-body electric's: the body starts near fret 16.
#pragma once

#include <frethand/core/fretboard.hpp>

#include <algorithm>
#include <cmath>

namespace frethand {

// One bout of the body: an ellipse in the x-z plane, sizes as fractions of the scale length.
struct BodyBout {
  double centre;      // z of its centre
  double half_length; // along z
  double half_width;  // along x
};

struct GuitarBody {
  double top = -0.010;  // the body's top below the fretboard surface
  double depth = 0.045; // its thickness
  // The outline: the union of an upper (towards the neck) and a lower bout, joined by a smooth
  // maximum of their radii seen from `outline_centre` (star-shaped, a round waist).
  BodyBout upper_bout{0.78, 0.18, 0.215};
  BodyBout lower_bout{1.07, 0.225, 0.255};
  double outline_centre = 0.92;
  double start = 0.6; // where the body begins along the neck (fraction of the scale length)
  // The bridge: a plate from `bridge_front` before the saddles to `bridge_back` past them, up to
  // the strings' height, `bridge_margin` wider than the strings on each side.
  double bridge_front = 0.008, bridge_back = 0.03, bridge_margin = 0.012;
  // The picking zone: from the end of the fretboard (`board_overhang` past the last fret) to
  // `bridge_clearance` before the saddles.
  double board_overhang = 0.01;
  double bridge_clearance = 0.02;
  // The forearm rest: the bass-side (+x) edge of the lower bout, where the picking hand's
  // forearm crosses the body's edge (picking_hand.hpp), on the top's plane. An arc of the outline
  // between two directions from `outline_centre`, angles from +x towards the nut (negative: away
  // from the neck): from -10 degrees, just before the bridge where the waist turns into the lower
  // bout, past the bout's widest point (-30) to -70, near the body's end.
  double forearm_rest_from = -10 * kPi / 180, forearm_rest_to = -70 * kPi / 180;

  // Distance from the outline centre to the outline in direction (dx, dz) (a unit vector).
  double outline_radius(const Fretboard& board, double dx, double dz) const {
    const double length = board.scale_length, centre = outline_centre * length;
    double sum = 0;
    for (const BodyBout& b : {upper_bout, lower_bout}) {
      const double hl = b.half_length * length, hw = b.half_width * length;
      // The ray centre + t (dx, dz) leaves the ellipse at the positive root.
      const double q = centre - b.centre * length;
      const double qa = dx * dx / (hw * hw) + dz * dz / (hl * hl);
      const double qb = 2 * q * dz / (hl * hl);
      const double qc = q * q / (hl * hl) - 1;
      const double t = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
      sum += std::pow(t, 6);
    }
    return std::pow(sum, 1.0 / 6);
  }
  // The forearm rest's point at u (0: its bridge end, 1: its far end), on the top's plane.
  Vec3 forearm_rest_point(const Fretboard& board, double u) const {
    const double angle = forearm_rest_from + (forearm_rest_to - forearm_rest_from) * u;
    const double dx = std::cos(angle), dz = -std::sin(angle);
    const double r = outline_radius(board, dx, dz);
    return Vec3(r * dx, top, outline_centre * board.scale_length + r * dz);
  }
  // Whether (x, z) lies inside the outline.
  bool contains(const Fretboard& board, double x, double z) const {
    const double dz = z - outline_centre * board.scale_length, r = std::hypot(x, dz);
    return r <= 0 || r <= outline_radius(board, x / r, dz / r);
  }

  // Where the fretboard ends, and the picking zone's extent along z.
  double board_end(const Fretboard& board) const {
    return board.fret_position(board.fret_count) + board_overhang;
  }
  double picking_zone_start(const Fretboard& board) const { return board_end(board); }
  double picking_zone_end(const Fretboard& board) const {
    return board.scale_length - bridge_clearance;
  }

  // How deep a point lies inside the solid guitar past the nut (0 outside): the body (below its
  // top, inside the outline), the bridge plate, and the fretboard where it runs over the body.
  double solid_depth(const Fretboard& board, const Vec3& p) const {
    double deepest = 0;
    if (p.y < top && p.y > top - depth && contains(board, p.x, p.z))
      deepest = std::min(top - p.y, p.y - (top - depth));
    const double saddle = board.scale_length;
    const double bridge_half = 0.5 * board.bridge_string_spread + bridge_margin;
    if (p.z > saddle - bridge_front && p.z < saddle + bridge_back && p.y < board.string_height &&
        p.y > top && std::abs(p.x) < bridge_half)
      deepest =
          std::max(deepest, std::min({board.string_height - p.y, bridge_half - std::abs(p.x),
                                      p.z - (saddle - bridge_front), saddle + bridge_back - p.z}));
    if (p.z <= board_end(board)) deepest = std::max(deepest, board.neck_depth(p));
    return deepest;
  }
};

// A string's axis at z (its centre, half a diameter below its top).
inline Vec3 string_axis_point(const Fretboard& board, int string, double z) {
  return Vec3(board.string_x(string, z), board.string_height - 0.5 * board.string_diameter, z);
}

// Shortest distance between the segments ab and cd (Ericson, Real-Time Collision Detection
// §5.1.9), for a bone or a plectrum against a string.
inline double segment_distance(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = d - c, w = a - c;
  const double uu = glm::dot(u, u), vv = glm::dot(v, v), uv = glm::dot(u, v);
  const double uw = glm::dot(u, w), vw = glm::dot(v, w);
  double s = 0, t = 0;
  if (uu <= 1e-18 && vv <= 1e-18) return glm::length(w);
  if (uu <= 1e-18) {
    t = std::clamp(vw / vv, 0.0, 1.0);
  } else if (vv <= 1e-18) {
    s = std::clamp(-uw / uu, 0.0, 1.0);
  } else {
    const double denom = uu * vv - uv * uv;
    s = denom > 1e-18 ? std::clamp((uv * vw - vv * uw) / denom, 0.0, 1.0) : 0.0;
    t = (uv * s + vw) / vv;
    if (t < 0) {
      t = 0;
      s = std::clamp(-uw / uu, 0.0, 1.0);
    } else if (t > 1) {
      t = 1;
      s = std::clamp((uv - uw) / uu, 0.0, 1.0);
    }
  }
  return glm::length(w + u * s - v * t);
}

// How deep a string lies inside a capsule (segment ab of radius r), metres (0 if apart).
inline double string_intrusion(const Fretboard& board, int string, const Vec3& a, const Vec3& b,
                               double radius) {
  const double gap = segment_distance(a, b, string_axis_point(board, string, 0.0),
                                      string_axis_point(board, string, board.scale_length));
  return std::max(0.0, radius + 0.5 * board.string_diameter - gap);
}

} // namespace frethand
