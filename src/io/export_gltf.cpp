// glTF 2.0 exporter (.gltf + .bin, .glb): skeleton nodes + skin per hand (the fretting hand, and
// the picking hand with its plectrum when given), one animation, the optional skinned hand
// meshes and guitar, per-string goal/contact marker nodes (docs/skeleton.md).
#include "animation_export.hpp"

#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/guitar_body.hpp>
#include <frethand/core/hand_mesh.hpp>
#include <frethand/core/picking_hand.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/io/export.hpp>
#include <frethand/plan/goals.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace frethand::io {

namespace {

// glTF enums (glTF 2.0 §5).
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kModeLines = 1, kModeTriangles = 4;

// A streaming JSON writer: enough for glTF (objects, arrays, strings, numbers, booleans).
class JsonWriter {
public:
  void begin_object() { open('{'); }
  void end_object() { close('}'); }
  void begin_array() { open('['); }
  void end_array() { close(']'); }
  void key(const char* k) {
    separate();
    string(k);
    text_ += ':';
    after_key_ = true;
  }
  void value(const std::string& s) {
    separate();
    string(s);
  }
  void value(const char* s) { value(std::string(s)); }
  void value(bool b) {
    separate();
    text_ += b ? "true" : "false";
  }
  void value(int v) { integer(static_cast<long long>(v)); }
  void value(std::size_t v) { integer(static_cast<long long>(v)); }
  // %.17g: min/max bounds must equal the stored float values exactly (the validator checks).
  void value(double v) {
    separate();
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    text_ += buf;
  }
  template <class T> void numbers(const T& values) {
    begin_array();
    for (double v : values) value(v);
    end_array();
  }
  template <class V> void field(const char* k, const V& v) { key(k), value(v); }
  // "k": {...} with body() writing the members.
  template <class F> void object(const char* k, F body) {
    key(k);
    begin_object();
    body();
    end_object();
  }
  // "k": [{...}, ...] with one object per item, each(item) writing its members.
  template <class Items, class F> void objects(const char* k, const Items& items, F each) {
    key(k);
    begin_array();
    for (const auto& item : items) {
      begin_object();
      each(item);
      end_object();
    }
    end_array();
  }
  const std::string& text() const { return text_; }

private:
  void integer(long long v) {
    separate();
    text_ += std::to_string(v);
  }
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) text_ += ',';
      first_.back() = false;
    }
  }
  void open(char c) {
    separate();
    text_ += c;
    first_.push_back(true);
  }
  void close(char c) {
    text_ += c;
    first_.pop_back();
  }
  void string(const std::string& s) {
    text_ += '"';
    for (const char ch : s) {
      const auto u = static_cast<unsigned char>(ch);
      if (ch == '"' || ch == '\\') {
        text_ += '\\';
        text_ += ch;
      } else if (u < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
        text_ += buf;
      } else {
        text_ += ch;
      }
    }
    text_ += '"';
  }
  std::string text_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

struct BufferView {
  std::size_t offset = 0, length = 0;
  int target = 0; // 0: none (animation and skin data)
};
struct Accessor {
  int view = 0;
  int component_type = kFloat;
  std::size_t count = 0;
  const char* type = "SCALAR";
  std::vector<double> min, max; // empty: not written
};
struct Primitive {
  std::vector<std::pair<const char*, int>> attributes;
  int indices = -1;
  int material = -1;
  int mode = kModeTriangles;
};
struct Material {
  const char* name;
  std::array<double, 4> color;
  double metallic, roughness;
  bool blend;
};
struct Node {
  std::string name;
  std::vector<int> children;
  Vec3 translation{0.0};
  Quat rotation{1, 0, 0, 0};
  Vec3 scale{1.0};
  int mesh = -1, skin = -1;
};
struct Sampler {
  int input, output;
  const char* interpolation;
};
struct Channel {
  int sampler, node;
  const char* path;
};

// Triangles of a closed shape, each wound counter-clockwise seen from outside (glTF's front
// face), i.e. its normal points away from a point inside the shape: any inside point of a convex
// shape, the centre of one that is star-shaped round it (the guitar's body).
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<std::uint32_t> indices;
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3& inside) {
    const Vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    if (glm::dot(n, positions[a] - inside) < 0) std::swap(b, c);
    indices.insert(indices.end(), {a, b, c});
  }
  // corner[i]: bit 0, 1, 2 of i choose the end along the box's first, second, third edge.
  void box(const std::array<Vec3, 8>& corner) {
    const auto base = static_cast<std::uint32_t>(positions.size());
    Vec3 centre(0.0);
    for (const Vec3& c : corner) positions.push_back(c), centre += c / 8.0;
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int b = 1 << ((axis + 1) % 3), c = 1 << ((axis + 2) % 3), a = side << axis;
        const std::uint32_t q[4] = {base + a, base + (a | b), base + (a | b | c), base + (a | c)};
        triangle(q[0], q[1], q[2], centre);
        triangle(q[0], q[2], q[3], centre);
      }
  }
};

TriangleMesh uv_sphere(double radius) {
  constexpr int rings = 6, segments = 10;
  TriangleMesh m;
  m.positions.push_back(Vec3(0, radius, 0));
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double polar = kPi * r / rings, azimuth = 2 * kPi * s / segments;
      m.positions.push_back(radius * Vec3(std::sin(polar) * std::cos(azimuth), std::cos(polar),
                                          std::sin(polar) * std::sin(azimuth)));
    }
  m.positions.push_back(Vec3(0, -radius, 0));
  const auto ring = [&](int r, int s) {
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  const auto bottom = static_cast<std::uint32_t>(m.positions.size() - 1);
  const Vec3 centre(0.0);
  for (int s = 0; s < segments; ++s) {
    m.triangle(0, ring(1, s), ring(1, s + 1), centre);
    m.triangle(bottom, ring(rings - 1, s), ring(rings - 1, s + 1), centre);
    for (int r = 1; r + 1 < rings; ++r) {
      m.triangle(ring(r, s), ring(r + 1, s), ring(r + 1, s + 1), centre);
      m.triangle(ring(r, s), ring(r + 1, s + 1), ring(r, s + 1), centre);
    }
  }
  return m;
}

void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}
void put_f32(std::vector<unsigned char>& out, float f) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  put_u32(out, bits); // glTF is little-endian whatever the host is
}

// Everything of one glTF asset, then its JSON and binary buffer.
class GltfBuilder {
public:
  GltfBuilder(const std::vector<Pose>& poses, double fps, const Score& score,
              const Fretboard& board, const HandSkeleton& hand,
              const AnimationExportOptions& options, const PickingTrack* picking)
      : poses_(poses), fps_(fps), score_(score), board_(board), hand_(hand), options_(options),
        picking_(picking), offsets_{engine_bone_offsets(hand, HandSide::fretting),
                                    engine_bone_offsets(hand, HandSide::picking)},
        forearm_(picking && !picking->forearm.empty()) {}

  void build() {
    nodes_.push_back(Node{kNeckJointName, {}, Vec3(0.0), Quat(1, 0, 0, 0), Vec3(1.0), -1, -1});
    for (int s = 0; s < hand_count(); ++s) {
      const HandSide side = static_cast<HandSide>(s);
      skeleton(side);
      if (side == HandSide::picking && forearm_) {
        // The forearm node in its first frame's place, the picking hand's wrist under it.
        const detail::ForearmLocal f = first_forearm();
        nodes_.push_back(Node{forearm_name(options_.naming),
                              {joint_node(side, wrist)},
                              f.elbow,
                              matrix_to_quat(f.rotation),
                              Vec3(1.0),
                              -1,
                              -1});
        forearm_node_ = static_cast<int>(nodes_.size() - 1);
        nodes_[0].children.push_back(forearm_node_);
      } else {
        nodes_[0].children.push_back(joint_node(side, wrist));
      }
    }
    if (picking_ && picking_->plectrum) plectrum();
    if (options_.gltf_fretboard_mesh) fretboard(), guitar();
    animation();
    if (options_.gltf_hand_mesh)
      for (int s = 0; s < hand_count(); ++s) hand_mesh(static_cast<HandSide>(s));
  }

  std::string json(const std::string& buffer_uri) const;
  const std::vector<unsigned char>& bin() const { return bin_; }

private:
  int hand_count() const { return picking_ ? 2 : 1; }
  int joint_node(HandSide side, int joint) const {
    return first_joint_node_[static_cast<int>(side)] + joint;
  }
  const std::vector<Pose>& hand_poses(HandSide side) const {
    return side == HandSide::fretting ? poses_ : picking_->poses;
  }

  // ---- binary data ----
  // A buffer view opens at the buffer's end, 4-byte aligned (every accessor's data is), the
  // caller appends its bytes to bin_, and close_view records the view.
  std::size_t open_view() {
    while (bin_.size() % 4) bin_.push_back(0);
    return bin_.size();
  }
  int close_view(std::size_t start, int target) {
    views_.push_back(BufferView{start, bin_.size() - start, target});
    return static_cast<int>(views_.size() - 1);
  }
  int accessor(Accessor a) {
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size() - 1);
  }
  // Floats of `components` per element; bounds (of the stored floats) when asked.
  template <class Values>
  int floats(const Values& values, int components, const char* type, int target, bool bounds) {
    const std::size_t start = open_view();
    std::vector<double> lo(bounds ? components : 0, 0.0), hi(lo);
    for (std::size_t i = 0; i < values.size(); ++i) {
      const float f = static_cast<float>(values[i]);
      put_f32(bin_, f);
      if (!bounds) continue;
      const std::size_t c = i % components;
      if (i < static_cast<std::size_t>(components) || f < lo[c]) lo[c] = f;
      if (i < static_cast<std::size_t>(components) || f > hi[c]) hi[c] = f;
    }
    return accessor(Accessor{close_view(start, target), kFloat, values.size() / components, type,
                             std::move(lo), std::move(hi)});
  }
  int vec3s(const std::vector<Vec3>& v, int target, bool bounds) {
    std::vector<float> flat;
    flat.reserve(3 * v.size());
    for (const Vec3& p : v)
      flat.insert(flat.end(),
                  {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
    return floats(flat, 3, "VEC3", target, bounds);
  }
  int indices(const std::vector<std::uint32_t>& idx) {
    const std::size_t start = open_view();
    for (std::uint32_t i : idx) put_u32(bin_, i);
    return accessor(Accessor{
        close_view(start, kElementArrayBuffer), kUnsignedInt, idx.size(), "SCALAR", {}, {}});
  }
  int material(const Material& m) {
    materials_.push_back(m);
    return static_cast<int>(materials_.size() - 1);
  }
  int mesh_index(const char* name, std::vector<Primitive> primitives) {
    meshes_.push_back({name, std::move(primitives)});
    return static_cast<int>(meshes_.size() - 1);
  }
  Primitive triangles(const TriangleMesh& m, int mat) {
    Primitive p;
    p.attributes.push_back({"POSITION", vec3s(m.positions, kArrayBuffer, true)});
    p.indices = indices(m.indices);
    p.material = mat;
    return p;
  }

  // ---- skeleton: joint nodes in the bind pose, inverse bind matrices ----
  // The bind (and static node) pose: every finger angle zero (straight fingers, the thumb on its
  // rest frame) at a wrist placement: rest_pose()'s for the fretting hand, the first frame's for
  // the picking hand (its rest lies over the body).
  Pose bind_pose(HandSide side) const {
    const Pose wrist_from = side == HandSide::fretting ? rest_pose() : picking_->poses.front();
    Pose p{};
    for (int i = 0; i < kWristDofs; ++i) p[i] = wrist_from[i];
    return p;
  }

  // The picking hand's forearm in the first frame (the bind pose's wrist).
  detail::ForearmLocal first_forearm() const {
    const HandFrames bind = forward_kinematics(hand_, bind_pose(HandSide::picking));
    return detail::forearm_local(picking_->forearm.front().elbow, bind.position[wrist],
                                 bind.rotation[wrist]);
  }

  void skeleton(HandSide side) {
    const int s = static_cast<int>(side);
    first_joint_node_[s] = static_cast<int>(nodes_.size());
    const HandFrames bind = forward_kinematics(hand_, bind_pose(side));
    EngineLocalPose local = engine_local_pose(bind, offsets_[s], side);
    if (side == HandSide::picking && forearm_) {
      const detail::ForearmLocal f = first_forearm();
      local.translation[wrist] = f.wrist_translation;
      local.rotation[wrist] = f.wrist_rotation;
    }
    std::vector<double> ibm;
    for (int j = 0; j < kJointCount; ++j) {
      Node n;
      n.name = joint_name(j, options_.naming, side);
      n.translation = local.translation[j];
      n.rotation = matrix_to_quat(local.rotation[j]);
      for (int c = j + 1; c < kJointCount; ++c)
        if (kParent[c] == j) n.children.push_back(joint_node(side, c));
      nodes_.push_back(n);
      // Inverse of the joint's world transform [R p; 0 1] is [R^T  -R^T p; 0 1].
      const Mat3 rt = glm::transpose(to_engine_frame(bind.rotation[j], side));
      const Vec3 t = -(rt * to_engine_frame(bind.position[j], side));
      for (int col = 0; col < 3; ++col)
        ibm.insert(ibm.end(), {rt[col][0], rt[col][1], rt[col][2], 0.0});
      ibm.insert(ibm.end(), {t.x, t.y, t.z, 1.0});
    }
    inverse_bind_[s] = floats(ibm, 16, "MAT4", 0, false);
  }

  // The plectrum under the picking hand's wrist (it is rigid in the grip): a flat triangle from
  // its grip centre to its tip, as thick as a medium pick, its faces across the hand's z (the
  // line from the index's side to the thumb's pad).
  void plectrum() {
    const Vec3 reach = picking_->plectrum_tip - picking_->plectrum_grip;
    const Vec3 along = glm::normalize(reach);
    const Vec3 z(0, 0, 1);
    const Vec3 face = glm::normalize(z - along * glm::dot(z, along));
    const Vec3 side = glm::cross(along, face);
    const double length = glm::length(reach), half = 0.5 * Plectrum{}.thickness;
    const Vec3 corner[3] = {reach, -0.7 * length * along + 0.9 * length * side,
                            -0.7 * length * along - 0.9 * length * side};
    TriangleMesh m;
    for (double h : {-half, half})
      for (const Vec3& c : corner) m.positions.push_back(c + h * face);
    const Vec3 inside = (corner[0] + corner[1] + corner[2]) / 3.0;
    m.triangle(0, 1, 2, inside);
    m.triangle(3, 4, 5, inside);
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t next = (k + 1) % 3;
      m.triangle(k, next, 3 + next, inside);
      m.triangle(k, 3 + next, 3 + k, inside);
    }
    Node n;
    n.name = kPlectrumName;
    n.translation = picking_->plectrum_grip;
    n.mesh =
        mesh_index(kPlectrumName,
                   {triangles(m, material({"plectrum", {0.95, 0.55, 0.1, 1}, 0.0, 0.4, false}))});
    nodes_.push_back(n);
    nodes_[joint_node(HandSide::picking, wrist)].children.push_back(
        static_cast<int>(nodes_.size() - 1));
  }

  // ---- meshes ----
  // The skinned hand (core/hand_mesh.hpp) in the bind pose, in the engine frame: the fretting
  // hand's mirrored like every position, and each triangle reversed, since the mirror turns the
  // winding round; the picking hand's as it is.
  void hand_mesh(HandSide side) {
    const int s = static_cast<int>(side);
    const HandMesh mesh = build_hand_mesh(hand_);
    const SkinnedHandMesh bind = skin_hand_mesh(mesh, hand_, bind_pose(side));
    std::vector<Vec3> positions, normals;
    for (std::size_t v = 0; v < mesh.position.size(); ++v) {
      positions.push_back(to_engine_frame(bind.position[v], side));
      normals.push_back(to_engine_frame(bind.normal[v], side));
    }
    std::vector<std::uint32_t> triangles = mesh.index;
    if (side == HandSide::fretting)
      for (std::size_t t = 0; t < triangles.size(); t += 3)
        std::swap(triangles[t + 1], triangles[t + 2]);
    Primitive p;
    p.attributes.push_back({"POSITION", vec3s(positions, kArrayBuffer, true)});
    p.attributes.push_back({"NORMAL", vec3s(normals, kArrayBuffer, false)});
    const std::size_t start = open_view();
    std::vector<float> weights;
    for (std::size_t v = 0; v < mesh.position.size(); ++v) {
      std::array<float, kMaxJointInfluences> w{};
      for (int i = 0; i < kMaxJointInfluences; ++i) {
        bin_.push_back(static_cast<unsigned char>(mesh.joint[v][i]));
        w[i] = static_cast<float>(mesh.weight[v][i]);
      }
      // The heaviest takes the float rounding, so every stored sum is 1 to float precision.
      w[0] = 1.0f - (w[1] + w[2] + w[3]);
      weights.insert(weights.end(), w.begin(), w.end());
    }
    p.attributes.push_back({"JOINTS_0", accessor(Accessor{close_view(start, kArrayBuffer),
                                                          kUnsignedByte,
                                                          mesh.position.size(),
                                                          "VEC4",
                                                          {},
                                                          {}})});
    p.attributes.push_back({"WEIGHTS_0", floats(weights, 4, "VEC4", kArrayBuffer, false)});
    p.indices = indices(triangles);
    if (skin_material_ < 0)
      skin_material_ = material({"skin", {0.87, 0.67, 0.55, 1}, 0.0, 0.6, false});
    p.material = skin_material_;
    // A skinned mesh node sits at the scene root without a transform: glTF ignores it.
    Node n;
    n.name = side == HandSide::fretting ? "hand_mesh" : "picking_hand_mesh";
    n.mesh = mesh_index(side == HandSide::fretting ? "hand" : "picking_hand", {p});
    n.skin = s;
    nodes_.push_back(n);
    hand_mesh_nodes_.push_back(static_cast<int>(nodes_.size() - 1));
  }

  // Board slab (top = the fretboard surface, as thick as the neck's board), fret wires (the nut
  // is wire 0) and strings.
  void fretboard() {
    const double end = board_.fret_position(board_.fret_count) + 0.01;
    const double thickness = board_.neck.fretboard_thickness;
    const auto half_width = [&](double z) { return 0.5 * board_.neck_width(z); };
    std::array<Vec3, 8> corner;
    for (int i = 0; i < 8; ++i) {
      const double z = i & 4 ? end : 0.0;
      corner[i] =
          mirror_to_engine(Vec3((i & 1 ? 1 : -1) * half_width(z), i & 2 ? 0.0 : -thickness, z));
    }
    TriangleMesh slab;
    slab.box(corner);
    std::vector<Vec3> lines;
    for (int n = 0; n <= board_.fret_count; ++n) {
      const double z = board_.fret_position(n);
      lines.push_back(mirror_to_engine(Vec3(-half_width(z), board_.fret_height, z)));
      lines.push_back(mirror_to_engine(Vec3(half_width(z), board_.fret_height, z)));
    }
    const double bridge = board_.scale_length;
    for (int s = 1; s <= board_.string_count(); ++s) {
      lines.push_back(mirror_to_engine(Vec3(board_.string_x(s, 0), board_.string_height, 0)));
      lines.push_back(
          mirror_to_engine(Vec3(board_.string_x(s, bridge), board_.string_height, bridge)));
    }
    Primitive wires;
    wires.attributes.push_back({"POSITION", vec3s(lines, kArrayBuffer, true)});
    wires.material = material({"metal", {0.75, 0.75, 0.72, 1}, 1.0, 0.35, false});
    wires.mode = kModeLines;
    Node n;
    n.name = "fretboard";
    n.mesh = mesh_index(
        "fretboard",
        {triangles(slab, material({"rosewood", {0.23, 0.13, 0.08, 1}, 0.0, 0.8, false})), wires});
    nodes_.push_back(n);
    nodes_[0].children.push_back(static_cast<int>(nodes_.size() - 1));
  }

  // The rest of the guitar, so that a hand's place reads at a glance: the neck's back (the
  // half-elliptic section the penetration metric uses, fretboard.hpp), the nut, a headstock
  // beyond it, and a flat body outline with the bridge where the strings end. Body sizes are
  // fractions of the scale length (a solid-body electric's: the body starts near fret 16).
  void guitar() {
    const double length = board_.scale_length;
    const double board = board_.neck.fretboard_thickness;
    const double back = board_.neck.thickness - board;
    const double body_start = body_.start * length, body_top = body_.top, body_depth = body_.depth;
    // Neck back: half-ellipses under the board, from the headstock into the body.
    TriangleMesh neck;
    constexpr int around = 24;
    const double z_from = -0.01, z_to = body_start + 0.03;
    const auto section = [&](double z, int k) {
      const double a = kPi * k / around, half = 0.5 * board_.neck_width(std::max(z, 0.0));
      return mirror_to_engine(Vec3(half * std::cos(a), -board - back * std::sin(a), z));
    };
    const Vec3 neck_inside = mirror_to_engine(Vec3(0, -board - 0.4 * back, 0.5 * (z_from + z_to)));
    for (int k = 0; k <= around; ++k) neck.positions.push_back(section(z_from, k));
    for (int k = 0; k <= around; ++k) neck.positions.push_back(section(z_to, k));
    const auto ring = [&](int end, int k) {
      return static_cast<std::uint32_t>(end * (around + 1) + k);
    };
    for (int k = 0; k < around; ++k) {
      neck.triangle(ring(0, k), ring(0, k + 1), ring(1, k + 1), neck_inside);
      neck.triangle(ring(0, k), ring(1, k + 1), ring(1, k), neck_inside);
    }
    for (int end = 0; end < 2; ++end)
      for (int k = 1; k + 1 <= around; ++k)
        neck.triangle(ring(end, 0), ring(end, k), ring(end, k + 1), neck_inside);
    neck.triangle(ring(0, 0), ring(0, around), ring(1, around), neck_inside);
    neck.triangle(ring(0, 0), ring(1, around), ring(1, 0), neck_inside);

    // Nut: the strings' rest at wire 0, a bone-coloured bar just behind it.
    const double nut_half = 0.5 * board_.nut_width;
    TriangleMesh nut;
    nut.box(prism({{{-nut_half, -0.005}, {nut_half, -0.005}, {nut_half, 0.0}, {-nut_half, 0.0}}},
                  -board, board_.string_height));

    // Headstock: a flat paddle behind the nut, a little below the board's surface.
    const Outline paddle = {{-nut_half, -0.005}, {nut_half, -0.005}, {0.040, -0.05},
                            {0.042, -0.14},      {0.022, -0.165},    {-0.026, -0.165},
                            {-0.042, -0.13},     {-0.038, -0.05}};
    const TriangleMesh headstock = extrude(paddle, -0.018, -0.004, mean(paddle));

    // Body: the outline of guitar_body.hpp (two bouts joined smoothly, star-shaped round its
    // centre).
    const double centre = body_.outline_centre * length;
    Outline outline;
    constexpr int outline_points = 96;
    for (int k = 0; k < outline_points; ++k) {
      const double a = 2 * kPi * k / outline_points, dx = std::cos(a), dz = std::sin(a);
      const double r = body_.outline_radius(board_, dx, dz);
      outline.push_back({r * dx, centre + r * dz});
    }
    const TriangleMesh body = extrude(outline, body_top - body_depth, body_top, {0.0, centre});

    // Bridge: a plate under the strings' ends, up to the strings' height.
    const double bridge_half = 0.5 * board_.bridge_string_spread + body_.bridge_margin;
    const double bridge_from = length - body_.bridge_front, bridge_to = length + body_.bridge_back;
    TriangleMesh bridge;
    bridge.box(prism({{{-bridge_half, bridge_from},
                       {bridge_half, bridge_from},
                       {bridge_half, bridge_to},
                       {-bridge_half, bridge_to}}},
                     body_top, board_.string_height));

    const int wood = material({"walnut", {0.32, 0.18, 0.10, 1}, 0.0, 0.55, false});
    Node n;
    n.name = "guitar";
    n.mesh = mesh_index(
        "guitar", {triangles(neck, wood), triangles(headstock, wood),
                   triangles(nut, material({"bone", {0.93, 0.9, 0.82, 1}, 0.0, 0.5, false})),
                   triangles(body, material({"body", {0.30, 0.55, 0.52, 1}, 0.0, 0.45, false})),
                   triangles(bridge, material({"chrome", {0.8, 0.8, 0.82, 1}, 1.0, 0.3, false}))});
    nodes_.push_back(n);
    nodes_[0].children.push_back(static_cast<int>(nodes_.size() - 1));
  }

  // A convex quadrilateral (x, z) in the fretboard frame between heights y0 < y1, mirrored to
  // the engine frame, as the corners TriangleMesh::box takes (bits 0 and 2 walk the
  // quadrilateral's two edges, bit 1 picks the height).
  static std::array<Vec3, 8> prism(const std::array<std::pair<double, double>, 4>& q, double y0,
                                   double y1) {
    std::array<Vec3, 8> corner;
    const int bits[4] = {0, 1, 5, 4};
    for (int c = 0; c < 4; ++c)
      for (int up = 0; up < 2; ++up)
        corner[bits[c] | (up << 1)] = mirror_to_engine(Vec3(q[c].first, up ? y1 : y0, q[c].second));
    return corner;
  }

  using Outline = std::vector<std::pair<double, double>>; // (x, z) points in order

  static std::pair<double, double> mean(const Outline& outline) {
    std::pair<double, double> c{0, 0};
    for (const auto& [x, z] : outline)
      c.first += x / outline.size(), c.second += z / outline.size();
    return c;
  }

  // A flat slab between heights y0 < y1 of an outline that is star-shaped round `centre` (a
  // convex one is, round its mean): fans on the two faces, quads round the side. Every face
  // then looks away from the centre, which orients the triangles.
  static TriangleMesh extrude(const Outline& outline, double y0, double y1,
                              std::pair<double, double> centre) {
    TriangleMesh m;
    const auto n = static_cast<std::uint32_t>(outline.size());
    for (double y : {y0, y1})
      for (const auto& [x, z] : outline) m.positions.push_back(mirror_to_engine(Vec3(x, y, z)));
    for (double y : {y0, y1})
      m.positions.push_back(mirror_to_engine(Vec3(centre.first, y, centre.second)));
    const Vec3 inside = mirror_to_engine(Vec3(centre.first, 0.5 * (y0 + y1), centre.second));
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t next = (k + 1) % n;
      m.triangle(2 * n, k, next, inside);
      m.triangle(2 * n + 1, n + k, n + next, inside);
      m.triangle(k, next, n + next, inside);
      m.triangle(k, n + next, n + k, inside);
    }
    return m;
  }

  // ---- animation ----
  int sampler(int output, const char* interpolation) {
    samplers_.push_back(Sampler{time_accessor_, output, interpolation});
    return static_cast<int>(samplers_.size() - 1);
  }

  void animation() {
    std::vector<double> times(poses_.size());
    for (std::size_t k = 0; k < poses_.size(); ++k) times[k] = static_cast<double>(k) / fps_;
    // One reservation for the keys (time, wrist, 21 rotations, 2 vec3 per marker), so the
    // buffer of a long take is not copied while it grows.
    const int strings = board_.string_count();
    bin_.reserve(bin_.size() + 64 +
                 poses_.size() * 4 * (1 + hand_count() * (3 + 4 * kJointCount) + 12 * strings));
    time_accessor_ = floats(times, 1, "SCALAR", 0, true);
    const char* joint_interpolation = options_.gltf_step ? "STEP" : "LINEAR";

    const std::size_t frames = poses_.size();
    for (int s = 0; s < hand_count(); ++s)
      joint_tracks(static_cast<HandSide>(s), joint_interpolation);
    std::vector<std::vector<Vec3>> marker_position(2 * strings, std::vector<Vec3>(frames));
    std::vector<std::vector<Vec3>> marker_scale(2 * strings, std::vector<Vec3>(frames));
    const GoalTrack goals(score_, fps_);
    for (std::size_t k = 0; k < frames; ++k) {
      const HandFrames frames_k = forward_kinematics(hand_, poses_[k]);
      const FretSet contacts = detect_contacts(frames_k, board_, hand_);
      const FretSet* sets[2] = {&goals.at(k), &contacts};
      for (int kind = 0; kind < 2; ++kind)
        for (int s = 1; s <= strings; ++s) {
          const int fret = sets[kind]->fret[s - 1];
          const std::size_t m = kind * strings + (s - 1);
          // Hidden markers keep their last place, so STEP keys never fly across the board.
          marker_position[m][k] = fret > 0 ? mirror_to_engine(board_.goal_point(s, fret))
                                  : k > 0  ? marker_position[m][k - 1]
                                           : mirror_to_engine(board_.goal_point(s, 1));
          marker_scale[m][k] = Vec3(fret > 0 ? 1.0 : 0.0);
        }
    }
    if (!options_.gltf_markers) return;

    const int goal_mesh = mesh_index(
        "goal_marker",
        {triangles(uv_sphere(0.006), material({"goal", {0.15, 0.35, 1.0, 0.45}, 0.0, 0.5, true}))});
    const int contact_mesh = mesh_index(
        "contact_marker",
        {triangles(uv_sphere(0.004), material({"contact", {1.0, 0.1, 0.1, 1}, 0.0, 0.5, false}))});
    for (int m = 0; m < 2 * strings; ++m) {
      const bool goal = m < strings;
      Node n;
      n.name = std::string(goal ? "goal_s" : "contact_s") + std::to_string(m % strings + 1);
      n.mesh = goal ? goal_mesh : contact_mesh;
      n.translation = marker_position[m][0];
      n.scale = marker_scale[m][0];
      nodes_.push_back(n);
      const int node = static_cast<int>(nodes_.size() - 1);
      nodes_[0].children.push_back(node);
      channels_.push_back(
          Channel{sampler(vec3s(marker_position[m], 0, false), "STEP"), node, "translation"});
      channels_.push_back(
          Channel{sampler(vec3s(marker_scale[m], 0, false), "STEP"), node, "scale"});
    }
  }

  // q and -q are one rotation; LINEAR interpolation needs the nearer of the two.
  static void append_rotation(const Mat3& r, bool first, Quat& previous,
                              std::vector<float>& track) {
    Quat q = matrix_to_quat(r);
    if (!first && glm::dot(q, previous) < 0) q = -q;
    previous = q;
    for (double c : {q.x, q.y, q.z, q.w}) track.push_back(static_cast<float>(c));
  }

  // One hand's channels: its wrist's translation and every joint's rotation; the picking hand's
  // forearm's translation and rotation, its wrist's then relative to it.
  void joint_tracks(HandSide side, const char* interpolation) {
    const int s = static_cast<int>(side);
    const std::vector<Pose>& poses = hand_poses(side);
    const bool forearm = side == HandSide::picking && forearm_;
    std::vector<Vec3> wrist_track(poses.size()), forearm_track(forearm ? poses.size() : 0);
    std::vector<std::vector<float>> rotation_track(kJointCount);
    std::vector<float> forearm_rotation_track;
    std::array<Quat, kJointCount> previous;
    Quat previous_forearm;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      EngineLocalPose local =
          engine_local_pose(forward_kinematics(hand_, poses[k]), offsets_[s], side);
      if (forearm) {
        const detail::ForearmLocal f = detail::forearm_local(
            picking_->forearm[k].elbow, local.translation[wrist], local.rotation[wrist]);
        forearm_track[k] = f.elbow;
        append_rotation(f.rotation, k == 0, previous_forearm, forearm_rotation_track);
        local.translation[wrist] = f.wrist_translation;
        local.rotation[wrist] = f.wrist_rotation;
      }
      wrist_track[k] = local.translation[wrist];
      for (int j = 0; j < kJointCount; ++j)
        append_rotation(local.rotation[j], k == 0, previous[j], rotation_track[j]);
    }
    if (forearm) {
      channels_.push_back(Channel{sampler(vec3s(forearm_track, 0, false), interpolation),
                                  forearm_node_, "translation"});
      channels_.push_back(
          Channel{sampler(floats(forearm_rotation_track, 4, "VEC4", 0, false), interpolation),
                  forearm_node_, "rotation"});
    }
    channels_.push_back(Channel{sampler(vec3s(wrist_track, 0, false), interpolation),
                                joint_node(side, wrist), "translation"});
    for (int j = 0; j < kJointCount; ++j)
      channels_.push_back(
          Channel{sampler(floats(rotation_track[j], 4, "VEC4", 0, false), interpolation),
                  joint_node(side, j), "rotation"});
  }

  void write_extras(JsonWriter& j) const;

  const std::vector<Pose>& poses_;
  double fps_;
  const Score& score_;
  const Fretboard& board_;
  const GuitarBody body_{}; // the default body: its outline, bridge and depth are drawn
  const HandSkeleton& hand_;
  const AnimationExportOptions& options_;
  const PickingTrack* picking_;
  std::array<std::array<Vec3, kJointCount>, 2> offsets_; // per HandSide
  bool forearm_; // the picking hand's wrist hangs from its forearm node
  int forearm_node_ = -1;
  std::array<int, 2> first_joint_node_{-1, -1}, inverse_bind_{-1, -1};
  std::vector<int> hand_mesh_nodes_;
  int time_accessor_ = -1, skin_material_ = -1;

  std::vector<unsigned char> bin_;
  std::vector<BufferView> views_;
  std::vector<Accessor> accessors_;
  std::vector<Material> materials_;
  std::vector<std::pair<std::string, std::vector<Primitive>>> meshes_;
  std::vector<Node> nodes_;
  std::vector<Sampler> samplers_;
  std::vector<Channel> channels_;
};

// What a viewer needs beyond the nodes (three.js puts scene extras into scene.userData).
void GltfBuilder::write_extras(JsonWriter& j) const {
  j.object("extras", [&] {
    j.object("frethand", [&] {
      j.field("format_version", 1);
      j.field("fps", fps_);
      j.field("frames", poses_.size());
      j.field("strings", board_.string_count());
      j.field("skeleton", skeleton_naming_name(options_.naming));
      if (picking_) {
        j.field("picking_hand", joint_name(wrist, options_.naming, HandSide::picking));
        if (picking_->plectrum) j.field("plectrum", kPlectrumName);
        if (forearm_) {
          j.field("forearm", forearm_name(options_.naming));
          j.field("forearm_radius", kForearmRadius);
        }
      }
      j.field("frame", "engine: +x string 1 to string N, +y up from the fretboard, +z bridge "
                       "to nut (the fretboard frame with z negated)");
      if (!options_.gltf_markers) return;
      j.field("markers", "scale 1 shown, 0 hidden, STEP keys at the frame times; translation = "
                         "goal point of (string, fret)");
      for (const char* kind : {"goal", "contact"}) {
        j.key((std::string(kind) + "_markers").c_str());
        j.begin_array();
        for (int s = 1; s <= board_.string_count(); ++s)
          j.value(std::string(kind) + "_s" + std::to_string(s));
        j.end_array();
      }
    });
  });
}

std::string GltfBuilder::json(const std::string& buffer_uri) const {
  JsonWriter j;
  const int one[1] = {0};
  j.begin_object();
  j.object("asset", [&] {
    j.field("version", "2.0");
    j.field("generator", "frethand");
  });
  j.field("scene", 0);
  j.objects("scenes", one, [&](int) {
    j.field("name", "frethand");
    j.key("nodes");
    std::vector<int> roots{0};
    roots.insert(roots.end(), hand_mesh_nodes_.begin(), hand_mesh_nodes_.end());
    j.numbers(roots);
    write_extras(j);
  });
  j.objects("nodes", nodes_, [&](const Node& n) {
    j.field("name", n.name);
    if (!n.children.empty()) j.key("children"), j.numbers(n.children);
    if (n.mesh >= 0) j.field("mesh", n.mesh);
    if (n.skin >= 0) {
      j.field("skin", n.skin); // a skinned mesh node carries no transform
      return;
    }
    const Vec3 &t = n.translation, &s = n.scale;
    const Quat& r = n.rotation;
    j.key("translation"), j.numbers(std::array<double, 3>{t.x, t.y, t.z});
    j.key("rotation"), j.numbers(std::array<double, 4>{r.x, r.y, r.z, r.w});
    j.key("scale"), j.numbers(std::array<double, 3>{s.x, s.y, s.z});
  });
  const HandSide sides[2] = {HandSide::fretting, HandSide::picking};
  j.objects("skins", std::vector<HandSide>(sides, sides + hand_count()), [&](HandSide side) {
    j.field("name", side == HandSide::fretting ? "left_hand" : "right_hand");
    j.field("inverseBindMatrices", inverse_bind_[static_cast<int>(side)]);
    j.field("skeleton", 0);
    std::vector<int> joints;
    for (int k = 0; k < kJointCount; ++k) joints.push_back(joint_node(side, k));
    j.key("joints"), j.numbers(joints);
  });
  if (!meshes_.empty()) {
    j.objects("meshes", meshes_, [&](const auto& m) {
      j.field("name", m.first);
      j.objects("primitives", m.second, [&](const Primitive& p) {
        j.object("attributes", [&] {
          for (const auto& [attribute, acc] : p.attributes) j.field(attribute, acc);
        });
        if (p.indices >= 0) j.field("indices", p.indices);
        j.field("material", p.material);
        j.field("mode", p.mode);
      });
    });
    j.objects("materials", materials_, [&](const Material& m) {
      j.field("name", m.name);
      j.object("pbrMetallicRoughness", [&] {
        j.key("baseColorFactor"), j.numbers(m.color);
        j.field("metallicFactor", m.metallic);
        j.field("roughnessFactor", m.roughness);
      });
      if (m.blend) j.field("alphaMode", "BLEND");
      j.field("doubleSided", true);
    });
  }
  j.objects("animations", one, [&](int) {
    j.field("name", "performance");
    j.objects("samplers", samplers_, [&](const Sampler& s) {
      j.field("input", s.input);
      j.field("output", s.output);
      j.field("interpolation", s.interpolation);
    });
    j.objects("channels", channels_, [&](const Channel& c) {
      j.field("sampler", c.sampler);
      j.object("target", [&] {
        j.field("node", c.node);
        j.field("path", c.path);
      });
    });
  });
  j.objects("accessors", accessors_, [&](const Accessor& a) {
    j.field("bufferView", a.view);
    j.field("componentType", a.component_type);
    j.field("count", a.count);
    j.field("type", a.type);
    if (!a.min.empty()) j.key("min"), j.numbers(a.min), j.key("max"), j.numbers(a.max);
  });
  j.objects("bufferViews", views_, [&](const BufferView& v) {
    j.field("buffer", 0);
    j.field("byteOffset", v.offset);
    j.field("byteLength", v.length);
    if (v.target) j.field("target", v.target);
  });
  j.objects("buffers", one, [&](int) {
    j.field("byteLength", bin_.size());
    if (!buffer_uri.empty()) j.field("uri", buffer_uri);
  });
  j.end_object();
  return j.text();
}

// A relative URI reference for a file name (RFC 3986: unreserved characters kept).
std::string uri_for_file_name(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '-' || ch == '.' || ch == '_' || ch == '~') {
      out += ch;
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", u);
      out += buf;
    }
  }
  return out;
}

void write_file(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("write_gltf: cannot write " + path.string());
}

// GLB container (glTF 2.0 §4.4): header, JSON chunk padded with spaces, BIN chunk with zeros.
void write_glb(const std::filesystem::path& path, const std::string& json,
               const std::vector<unsigned char>& bin) {
  const std::size_t json_padded = (json.size() + 3) / 4 * 4, bin_padded = (bin.size() + 3) / 4 * 4;
  // GLB lengths are 32-bit: about 30 hours at 60 fps; longer takes need .gltf + .bin.
  if (28 + json_padded + bin_padded > 0xFFFFFFFFull)
    throw std::invalid_argument("write_gltf: " + path.string() +
                                ": too long for GLB (over 4 GiB); write .gltf instead");
  std::vector<unsigned char> head;
  put_u32(head, 0x46546C67u); // "glTF"
  put_u32(head, 2);
  put_u32(head, static_cast<std::uint32_t>(12 + 8 + json_padded + 8 + bin_padded));
  put_u32(head, static_cast<std::uint32_t>(json_padded));
  put_u32(head, 0x4E4F534Au); // "JSON"
  std::vector<unsigned char> bin_head;
  put_u32(bin_head, static_cast<std::uint32_t>(bin_padded));
  put_u32(bin_head, 0x004E4942u); // "BIN\0"
  std::ofstream out(path, std::ios::binary);
  const auto bytes = [&](const void* data, std::size_t n) {
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  };
  bytes(head.data(), head.size());
  bytes(json.data(), json.size());
  bytes("   ", json_padded - json.size());
  bytes(bin_head.data(), bin_head.size());
  bytes(bin.data(), bin.size());
  bytes("\0\0\0", bin_padded - bin.size());
  out.close();
  if (!out) throw std::runtime_error("write_gltf: cannot write " + path.string());
}

} // namespace

void write_gltf(const std::string& path, const std::vector<Pose>& poses, double fps,
                const Score& score, const Fretboard& board, const HandSkeleton& hand,
                const AnimationExportOptions& options, const PickingTrack* picking) {
  detail::check_animation_input(poses, fps, "write_gltf");
  detail::check_picking_track(poses, fps, picking, "write_gltf");
  std::filesystem::path file(path);
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".gltf" && ext != ".glb")
    throw std::invalid_argument("write_gltf: " + path + ": the name must end in .gltf or .glb");
  if (board.string_count() < 1 || board.string_count() > kMaxStrings)
    throw std::invalid_argument("write_gltf: the fretboard must have 1.." +
                                std::to_string(kMaxStrings) + " strings");
  GltfBuilder builder(poses, fps, score, board, hand, options, picking);
  builder.build();
  if (ext == ".glb") {
    write_glb(file, builder.json(""), builder.bin());
    return;
  }
  std::filesystem::path bin_path = file;
  bin_path.replace_extension(".bin");
  write_file(bin_path, builder.bin());
  const std::string json = builder.json(uri_for_file_name(bin_path.filename().string()));
  write_file(file, std::vector<unsigned char>(json.begin(), json.end()));
}

} // namespace frethand::io
