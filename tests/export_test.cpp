// Exporters: glTF read back with an independent JSON parser (nlohmann) and evaluated
// node by node against forward kinematics mirrored to the engine frame; the skinned hand mesh
// (core/hand_mesh.hpp) built and skinned on the CPU from the glTF's own data; BVH structure,
// channel continuity and argument errors. Blender (BVH, GLB) and the Khronos validator (glTF)
// are the external oracles in tests/export/ and tests/gltf/.
#include <frethand/core/engine_skeleton.hpp>
#include <frethand/core/hand_mesh.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/io/export.hpp>

#include "tab_note.hpp"

#include <doctest/doctest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace frethand;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using test::tab_note;

std::vector<Pose> random_poses(int count, unsigned seed) {
  std::mt19937 rng(seed);
  const JointLimits l = table2_limits();
  std::vector<Pose> poses(count);
  for (Pose& p : poses)
    for (int i = 0; i < kPoseSize; ++i) {
      std::uniform_real_distribution<double> u(std::max(l.lower[i], -4.0),
                                               std::min(l.upper[i], 4.0));
      p[i] = u(rng);
    }
  return poses;
}

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() /
                       ("frethand_export_test_" + std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  return dir;
}

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t u32(const std::vector<unsigned char>& b, std::size_t at) {
  REQUIRE(at + 4 <= b.size());
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (std::uint32_t(b[at + 3]) << 24);
}

struct Asset {
  json doc;
  std::vector<unsigned char> bin;
};

Asset load_gltf(const fs::path& path) {
  Asset a;
  const auto text = read_bytes(path);
  a.doc = json::parse(text.begin(), text.end());
  a.bin = read_bytes(path.parent_path() / a.doc["buffers"][0]["uri"].get<std::string>());
  return a;
}

// GLB: 12-byte header, then a JSON chunk and a BIN chunk (glTF 2.0 §4.4).
Asset load_glb(const fs::path& path) {
  const auto b = read_bytes(path);
  REQUIRE(u32(b, 0) == 0x46546C67u);
  REQUIRE(u32(b, 4) == 2);
  REQUIRE(u32(b, 8) == b.size());
  const std::uint32_t json_length = u32(b, 12);
  REQUIRE(u32(b, 16) == 0x4E4F534Au);
  Asset a;
  a.doc = json::parse(b.begin() + 20, b.begin() + 20 + json_length);
  const std::size_t bin_at = 20 + json_length;
  REQUIRE(u32(b, bin_at + 4) == 0x004E4942u);
  a.bin.assign(b.begin() + bin_at + 8, b.begin() + bin_at + 8 + u32(b, bin_at));
  return a;
}

std::vector<float> floats(const Asset& a, int accessor, int components) {
  const json& acc = a.doc["accessors"][accessor];
  REQUIRE(acc["componentType"] == 5126);
  const json& view = a.doc["bufferViews"][acc["bufferView"].get<int>()];
  const std::size_t offset = view.value("byteOffset", 0) + acc.value("byteOffset", 0);
  const std::size_t n = acc["count"].get<std::size_t>() * components;
  REQUIRE(offset + 4 * n <= a.bin.size());
  std::vector<float> out(n);
  std::memcpy(out.data(), a.bin.data() + offset, 4 * n);
  return out;
}

// Raw bytes of an accessor's elements (tightly packed: every accessor has its own view).
template <class T> std::vector<T> elements(const Asset& a, int accessor, int components) {
  const json& acc = a.doc["accessors"][accessor];
  const json& view = a.doc["bufferViews"][acc["bufferView"].get<int>()];
  const std::size_t offset = view.value("byteOffset", 0) + acc.value("byteOffset", 0);
  const std::size_t n = acc["count"].get<std::size_t>() * components;
  REQUIRE(offset + sizeof(T) * n <= a.bin.size());
  std::vector<T> out(n);
  std::memcpy(out.data(), a.bin.data() + offset, sizeof(T) * n);
  return out;
}

// World matrix of every node at animation key `frame` (or the static pose for frame < 0).
std::vector<glm::dmat4> world_at(const Asset& a, int frame) {
  const json& nodes = a.doc["nodes"];
  std::vector<glm::dvec3> t(nodes.size(), glm::dvec3(0)), s(nodes.size(), glm::dvec3(1));
  std::vector<glm::dquat> r(nodes.size(), glm::dquat(1, 0, 0, 0));
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const json& n = nodes[i];
    if (n.contains("translation"))
      t[i] = {n["translation"][0], n["translation"][1], n["translation"][2]};
    if (n.contains("scale")) s[i] = {n["scale"][0], n["scale"][1], n["scale"][2]};
    if (n.contains("rotation"))
      r[i] = glm::dquat(n["rotation"][3], n["rotation"][0], n["rotation"][1], n["rotation"][2]);
  }
  if (frame >= 0) {
    const json& anim = a.doc["animations"][0];
    for (const json& c : anim["channels"]) {
      const json& sampler = anim["samplers"][c["sampler"].get<int>()];
      const int node = c["target"]["node"];
      const std::string path = c["target"]["path"];
      const int comps = path == "rotation" ? 4 : 3;
      const std::vector<float> out = floats(a, sampler["output"], comps);
      const float* v = out.data() + static_cast<std::size_t>(frame) * comps;
      if (path == "translation") t[node] = {v[0], v[1], v[2]};
      if (path == "scale") s[node] = {v[0], v[1], v[2]};
      if (path == "rotation") r[node] = glm::normalize(glm::dquat(v[3], v[0], v[1], v[2]));
    }
  }
  std::vector<glm::dmat4> world(nodes.size(), glm::dmat4(1.0));
  std::vector<bool> done(nodes.size(), false);
  // Parents before children: walk down from the scene roots.
  std::vector<std::pair<int, glm::dmat4>> stack;
  for (const json& root : a.doc["scenes"][0]["nodes"]) stack.push_back({root, glm::dmat4(1.0)});
  while (!stack.empty()) {
    auto [i, parent] = stack.back();
    stack.pop_back();
    const glm::dmat4 local = glm::translate(glm::dmat4(1.0), t[i]) * glm::mat4_cast(r[i]) *
                             glm::scale(glm::dmat4(1.0), s[i]);
    world[i] = parent * local;
    done[i] = true;
    if (nodes[i].contains("children"))
      for (const json& c : nodes[i]["children"]) stack.push_back({c, world[i]});
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) REQUIRE(done[i]);
  return world;
}

int node_named(const Asset& a, const std::string& name) {
  const json& nodes = a.doc["nodes"];
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i]["name"] == name) return static_cast<int>(i);
  FAIL("no node named " << name);
  return -1;
}

Score two_notes() {
  Score s;
  s.notes.push_back(tab_note(2, 5, 0.0, 0.5));
  s.notes.push_back(tab_note(4, 7, 0.5, 0.5));
  return s;
}

// Animated joint positions equal mirrored FK at several keys; the static pose is the bind pose.
void check_asset(const Asset& a, const std::vector<Pose>& poses, double fps,
                 const HandSkeleton& hand, SkeletonNaming naming) {
  const json& anim = a.doc["animations"][0];
  const std::vector<float> times = floats(a, anim["samplers"][0]["input"], 1);
  REQUIRE(times.size() == poses.size());
  for (std::size_t k = 0; k < times.size(); ++k) CHECK(times[k] == doctest::Approx(k / fps));
  double worst = 0;
  for (int k : {0, 1, static_cast<int>(poses.size()) / 2, static_cast<int>(poses.size()) - 1}) {
    const std::vector<glm::dmat4> world = world_at(a, k);
    const HandFrames fk = forward_kinematics(hand, poses[k]);
    for (int j = 0; j < kJointCount; ++j) {
      const glm::dvec3 got(world[node_named(a, joint_name(j, naming))][3]);
      const Vec3 want = mirror_to_engine(fk.position[j]);
      worst = std::max(worst, glm::length(got - want));
      // The joint frames too: glTF's world rotation is M R M.
      const Mat3 want_r = mirror_to_engine(fk.rotation[j]);
      const Mat3 got_r(world[node_named(a, joint_name(j, naming))]);
      for (int c = 0; c < 3; ++c) CHECK(glm::length(got_r[c] - want_r[c]) < 1e-5);
    }
  }
  CHECK(worst < 1e-5);
  MESSAGE("largest joint position difference: " << worst << " m");

  // Inverse bind matrices invert the static (bind) pose's joint transforms.
  const json& skin = a.doc["skins"][0];
  const std::vector<float> ibm = floats(a, skin["inverseBindMatrices"], 16);
  const std::vector<glm::dmat4> bind = world_at(a, -1);
  for (std::size_t j = 0; j < skin["joints"].size(); ++j) {
    glm::dmat4 inv;
    for (int e = 0; e < 16; ++e) inv[e / 4][e % 4] = ibm[16 * j + e];
    const glm::dmat4 product = bind[skin["joints"][j].get<int>()] * inv;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) CHECK(product[c][r] == doctest::Approx(c == r).epsilon(1e-5));
  }
}

} // namespace

TEST_CASE("glTF and GLB read back: joint positions and frames equal mirrored FK, bind pose") {
  const fs::path dir = scratch_dir();
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Fretboard board;
  const std::vector<Pose> poses = random_poses(7, 17);
  const double fps = 30;
  io::AnimationExportOptions opt;
  io::write_gltf((dir / "take.gltf").string(), poses, fps, two_notes(), board, hand, opt);
  const Asset gltf = load_gltf(dir / "take.gltf");
  CHECK(gltf.doc["buffers"][0]["uri"] == "take.bin");
  check_asset(gltf, poses, fps, hand, SkeletonNaming::frethand);

  opt.naming = SkeletonNaming::mixamo;
  opt.gltf_step = true;
  io::write_gltf((dir / "take.glb").string(), poses, fps, two_notes(), board, hand, opt);
  const Asset glb = load_glb(dir / "take.glb");
  CHECK_FALSE(glb.doc["buffers"][0].contains("uri"));
  CHECK(glb.doc["animations"][0]["samplers"][0]["interpolation"] == "STEP");
  check_asset(glb, poses, fps, hand, SkeletonNaming::mixamo);
  fs::remove_all(dir);
}

TEST_CASE("hand mesh: closed, consistently wound, weights normalised, sized by the skeleton") {
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const HandMesh m = build_hand_mesh(hand);
  const std::size_t n = m.position.size();
  REQUIRE(n > 4000); // 20 vertices round every ring, rings every third of a girth
  CHECK(m.normal.size() == n);
  CHECK(m.joint.size() == n);
  CHECK(m.weight.size() == n);
  REQUIRE(m.index.size() % 3 == 0);
  // Every part is a closed surface wound one way: each directed edge once, its reverse once.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (std::size_t t = 0; t < m.index.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      REQUIRE(m.index[t + e] < n);
      ++edges[{m.index[t + e], m.index[t + (e + 1) % 3]}];
    }
  int open_or_twisted = 0;
  for (const auto& [edge, count] : edges)
    if (count != 1 || edges.count({edge.second, edge.first}) == 0) ++open_or_twisted;
  CHECK(open_or_twisted == 0);
  // Outwards: the enclosed volume is positive and every face agrees with its vertices' normals.
  double volume = 0;
  int against = 0;
  for (std::size_t t = 0; t < m.index.size(); t += 3) {
    const Vec3 &a = m.position[m.index[t]], &b = m.position[m.index[t + 1]],
               &c = m.position[m.index[t + 2]];
    volume += glm::dot(a, glm::cross(b, c)) / 6;
    const Vec3 face = glm::cross(b - a, c - a);
    const Vec3 normals = m.normal[m.index[t]] + m.normal[m.index[t + 1]] + m.normal[m.index[t + 2]];
    if (glm::dot(face, normals) <= 0) ++against;
  }
  CHECK(against == 0);
  // The parts' volumes summed (overlaps counted twice): about 0.3 l for the 193 mm hand.
  CHECK(volume > 2.0e-4);
  CHECK(volume < 6.0e-4);
  MESSAGE("parts' volume " << volume * 1000 << " l");
  for (std::size_t v = 0; v < n; ++v) {
    CHECK(glm::length(m.normal[v]) == doctest::Approx(1.0).epsilon(1e-12));
    double sum = 0;
    for (int i = 0; i < kMaxJointInfluences; ++i) {
      const double w = m.weight[v][i];
      CHECK(w >= 0);
      CHECK(m.joint[v][i] >= 0);
      CHECK(m.joint[v][i] < kJointCount);
      if (w == 0) CHECK(m.joint[v][i] == 0);
      if (i > 0) CHECK(w <= m.weight[v][i - 1]);
      sum += w;
    }
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-12));
  }
  // The same skeleton gives the same mesh; a larger hand, the same mesh scaled.
  const HandMesh again = build_hand_mesh(hand);
  CHECK(again.position == m.position);
  CHECK(again.index == m.index);
  const HandMesh big = build_hand_mesh(HandSkeleton::from_hand_length(0.193 * 1.25));
  REQUIRE(big.position.size() == n);
  double worst = 0;
  for (std::size_t v = 0; v < n; ++v)
    worst = std::max(worst, glm::length(big.position[v] - 1.25 * m.position[v]));
  CHECK(worst < 1e-12);
  // The same influences (an even split may list its two joints either way round).
  double weight_change = 0;
  for (std::size_t v = 0; v < n; ++v)
    for (int i = 0; i < kMaxJointInfluences; ++i) {
      if (m.weight[v][i] == 0) continue;
      double in_big = 0;
      for (int k = 0; k < kMaxJointInfluences; ++k)
        if (big.joint[v][k] == m.joint[v][i]) in_big += big.weight[v][k];
      weight_change = std::max(weight_change, std::abs(in_big - m.weight[v][i]));
    }
  CHECK(weight_change < 1e-9);
}

TEST_CASE("hand mesh: knuckles blend, fingertips are the pads, a bent finger stretches smoothly") {
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const HandMesh m = build_hand_mesh(hand);
  const HandFrames bind = forward_kinematics(hand, Pose{});
  // Across every joint that bends (not the tips: rigid with their DIP) some vertices are shared
  // evenly with the joint before it: no vertex jumps from one bone to the next.
  for (int j = 1; j < kJointCount; ++j) {
    const bool tip = j + 1 == kJointCount || kParent[j + 1] != j;
    if (tip) continue;
    int shared = 0;
    for (std::size_t v = 0; v < m.position.size(); ++v)
      for (int i = 0; i < kMaxJointInfluences; ++i)
        if (m.joint[v][i] == j && m.weight[v][i] > 0.3 && m.weight[v][i] < 0.7) ++shared;
    CHECK_MESSAGE(shared >= 20, "joint " << j << " shares " << shared << " vertices");
  }
  // A fingertip is a sphere of the pad radius round its tip joint: the nearest vertex lies one
  // pad radius away, so a pad in contact (docs/architecture.md §3) touches on the mesh too.
  for (int f = 1; f <= kFingerCount; ++f) {
    double nearest = 1;
    for (const Vec3& p : m.position)
      nearest = std::min(nearest, glm::length(p - bind.position[fingertip_joint(f)]));
    CHECK(nearest == doctest::Approx(hand.pad_radius).epsilon(1e-9));
  }
  // Curl the index (MCP 80, PIP 95, DIP 60 degrees): its skin moves, the little finger's does
  // not, and no edge of the mesh stretches past three times or shrinks below a fifth of its bind
  // length (a box-per-bone skin would tear apart at every knuckle).
  Pose p{};
  p[pose_index::mcp(1) + 2] = deg(80);
  p[pose_index::pip(1)] = deg(95);
  p[pose_index::dip(1)] = deg(60);
  const SkinnedHandMesh bent = skin_hand_mesh(m, hand, p);
  double index_moved = 0, little_moved = 0, longest = 0, shortest = 10;
  for (std::size_t v = 0; v < m.position.size(); ++v) {
    const double moved = glm::length(bent.position[v] - m.position[v]);
    if (m.joint[v][0] == finger_joint(1, 2)) index_moved = std::max(index_moved, moved);
    if (m.joint[v][0] == finger_joint(4, 2)) little_moved = std::max(little_moved, moved);
    CHECK(glm::length(bent.normal[v]) == doctest::Approx(1.0).epsilon(1e-12));
  }
  for (std::size_t t = 0; t < m.index.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = m.index[t + e], b = m.index[t + (e + 1) % 3];
      const double before = glm::length(m.position[a] - m.position[b]);
      if (before < 1e-9) continue;
      const double ratio = glm::length(bent.position[a] - bent.position[b]) / before;
      longest = std::max(longest, ratio), shortest = std::min(shortest, ratio);
    }
  CHECK(index_moved > 0.05);
  CHECK(little_moved < 1e-12);
  CHECK(longest < 3.0);
  CHECK(shortest > 0.2);
  MESSAGE("index curled: edges stretch " << shortest << " .. " << longest << " times");
}

// The skinned mesh of an exported glTF: attributes, skin over the joint nodes, and positions
// skinned on the CPU from the file's own nodes, animation and inverse bind matrices.
void check_skinned_mesh(const Asset& a, const std::vector<Pose>& poses, const HandSkeleton& hand) {
  const int node = node_named(a, "hand_mesh");
  const json& n = a.doc["nodes"][node];
  REQUIRE(n.contains("skin"));
  CHECK_FALSE(n.contains("translation"));
  const json& skin = a.doc["skins"][n["skin"].get<int>()];
  const json& prim = a.doc["meshes"][n["mesh"].get<int>()]["primitives"][0];
  const json& attr = prim["attributes"];
  for (const char* name : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"})
    REQUIRE(attr.contains(name));
  const HandMesh mesh = build_hand_mesh(hand);
  const std::size_t count = a.doc["accessors"][attr["POSITION"].get<int>()]["count"];
  CHECK(count == mesh.position.size());
  const std::vector<float> pos = floats(a, attr["POSITION"], 3);
  const std::vector<float> normal = floats(a, attr["NORMAL"], 3);
  const std::vector<float> weight = floats(a, attr["WEIGHTS_0"], 4);
  const std::vector<std::uint8_t> joint = elements<std::uint8_t>(a, attr["JOINTS_0"], 4);
  const std::vector<std::uint32_t> index = elements<std::uint32_t>(a, prim["indices"], 1);
  REQUIRE(normal.size() == 3 * count);
  REQUIRE(weight.size() == 4 * count);
  REQUIRE(joint.size() == 4 * count);
  const std::size_t joints = skin["joints"].size();
  CHECK(joints == kJointCount);
  for (std::size_t v = 0; v < count; ++v) {
    const glm::dvec3 nv(normal[3 * v], normal[3 * v + 1], normal[3 * v + 2]);
    CHECK(glm::length(nv) == doctest::Approx(1.0).epsilon(1e-6));
    double sum = 0;
    for (int i = 0; i < 4; ++i) {
      CHECK(joint[4 * v + i] < joints);
      CHECK(weight[4 * v + i] >= 0);
      sum += weight[4 * v + i];
    }
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-6));
  }
  // The mirror reverses the winding once more, so the file's triangles face outwards too.
  double volume = 0;
  const auto p_at = [&](std::uint32_t i) {
    return glm::dvec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
  };
  for (std::size_t t = 0; t < index.size(); t += 3)
    volume += glm::dot(p_at(index[t]), glm::cross(p_at(index[t + 1]), p_at(index[t + 2]))) / 6;
  CHECK(volume > 2.0e-4);

  std::vector<glm::dmat4> inverse_bind(joints);
  const std::vector<float> ibm = floats(a, skin["inverseBindMatrices"], 16);
  for (std::size_t j = 0; j < joints; ++j)
    for (int e = 0; e < 16; ++e) inverse_bind[j][e / 4][e % 4] = ibm[16 * j + e];
  // glTF skinning: v' = sum_i w_i (world(joint_i) * inverseBind_i) v.
  const auto skinned = [&](int frame) {
    const std::vector<glm::dmat4> world = world_at(a, frame);
    std::vector<glm::dmat4> jm(joints);
    for (std::size_t j = 0; j < joints; ++j)
      jm[j] = world[skin["joints"][j].get<int>()] * inverse_bind[j];
    std::vector<glm::dvec3> out(count);
    for (std::size_t v = 0; v < count; ++v) {
      glm::dvec4 sum(0.0);
      for (int i = 0; i < 4; ++i)
        sum += double(weight[4 * v + i]) * (jm[joint[4 * v + i]] * glm::dvec4(p_at(v), 1.0));
      out[v] = glm::dvec3(sum);
    }
    return out;
  };
  // The static node pose is the bind pose: skinning there changes nothing.
  const std::vector<glm::dvec3> at_bind = skinned(-1);
  double bind_error = 0;
  for (std::size_t v = 0; v < count; ++v)
    bind_error = std::max(bind_error, glm::length(at_bind[v] - p_at(v)));
  CHECK(bind_error < 1e-6);
  // Two frames: the mesh moves, and it is where the library's own skinning puts it.
  const int first = 0, last = static_cast<int>(poses.size()) - 1;
  const std::vector<glm::dvec3> f0 = skinned(first), f1 = skinned(last);
  double moved = 0, error = 0;
  for (int frame : {first, last}) {
    const SkinnedHandMesh want = skin_hand_mesh(mesh, hand, poses[frame]);
    const std::vector<glm::dvec3>& got = frame == first ? f0 : f1;
    for (std::size_t v = 0; v < count; ++v)
      error = std::max(error, glm::length(got[v] - mirror_to_engine(want.position[v])));
  }
  for (std::size_t v = 0; v < count; ++v) moved = std::max(moved, glm::length(f1[v] - f0[v]));
  CHECK(moved > 0.01);
  CHECK(error < 2e-5);
  MESSAGE("skinned glTF vs skin_hand_mesh: " << error << " m; largest move " << moved << " m");
}

TEST_CASE("glTF hand mesh: skinned over the joint nodes for every --skeleton naming") {
  const fs::path dir = scratch_dir();
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const std::vector<Pose> poses = random_poses(5, 23);
  for (int k = 0; k < kSkeletonNamingCount; ++k) {
    io::AnimationExportOptions opt;
    opt.naming = static_cast<SkeletonNaming>(k);
    const std::string naming = skeleton_naming_name(opt.naming);
    CAPTURE(naming);
    const fs::path file = dir / ("hand_" + naming + ".glb");
    io::write_gltf(file.string(), poses, 30, two_notes(), Fretboard{}, hand, opt);
    const Asset a = load_glb(file);
    check_asset(a, poses, 30, hand, opt.naming);
    check_skinned_mesh(a, poses, hand);
  }
  // Without the mesh the skin and joints stay, and so does the rest of the scene.
  io::AnimationExportOptions bare;
  bare.gltf_hand_mesh = false;
  io::write_gltf((dir / "bare.gltf").string(), poses, 30, two_notes(), Fretboard{}, hand, bare);
  const Asset b = load_gltf(dir / "bare.gltf");
  CHECK(b.doc["skins"].size() == 1);
  CHECK(b.doc["scenes"][0]["nodes"].size() == 1);
  fs::remove_all(dir);
}

TEST_CASE("glTF guitar: neck, headstock, body and bridge beside the fretboard") {
  const fs::path dir = scratch_dir();
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Fretboard board;
  io::write_gltf((dir / "g.gltf").string(), std::vector<Pose>(2, rest_pose()), 30, Score{}, board,
                 hand);
  const Asset a = load_gltf(dir / "g.gltf");
  const json& guitar = a.doc["nodes"][node_named(a, "guitar")];
  const json& prims = a.doc["meshes"][guitar["mesh"].get<int>()]["primitives"];
  REQUIRE(prims.size() == 5);
  // Bounds of everything (engine frame: z = -fretboard z): from the headstock beyond the nut
  // past the bridge, the body wider than the neck, everything below the strings.
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const json& p : prims) {
    const json& acc = a.doc["accessors"][p["attributes"]["POSITION"].get<int>()];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], acc["min"][c].get<double>());
      hi[c] = std::max(hi[c], acc["max"][c].get<double>());
    }
  }
  CHECK(hi.z > 0.1);                       // headstock
  CHECK(lo.z < -board.scale_length - 0.1); // the body's tail beyond the bridge
  CHECK(hi.x - lo.x > 0.25);               // the body's lower bout
  CHECK(hi.y == doctest::Approx(board.string_height));
  CHECK(lo.y < -board.neck.thickness);
  fs::remove_all(dir);
}

TEST_CASE("glTF goal and contact markers follow the goal track and the contacts") {
  const fs::path dir = scratch_dir();
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Fretboard board;
  // A hand whose index pad rests on string 2 in fret 5's zone: FK-placed from the rest pose by
  // moving the wrist so the tip lands on the goal point.
  Pose p = rest_pose();
  const Vec3 goal = board.goal_point(2, 5);
  const Vec3 tip = forward_kinematics(hand, p).position[fingertip_joint(1)];
  const Vec3 shift = goal + Vec3(0, hand.pad_radius, 0) - tip;
  for (int i = 0; i < 3; ++i) p[i] += shift[i];
  const std::vector<Pose> poses(40, p); // 40 frames at 40 fps: t = 0 .. 0.975 s
  io::write_gltf((dir / "m.gltf").string(), poses, 40, two_notes(), board, hand);
  const Asset a = load_gltf(dir / "m.gltf");
  const auto at = [&](int frame, const char* name) {
    return world_at(a, frame)[node_named(a, name)];
  };
  // Frame 10 (0.25 s): the note on string 2 fret 5 sounds; string 4's comes at 0.5 s.
  CHECK(at(10, "goal_s2")[0][0] == doctest::Approx(1.0));
  CHECK(glm::length(glm::dvec3(at(10, "goal_s2")[3]) - mirror_to_engine(goal)) < 1e-6);
  CHECK(at(10, "goal_s4")[0][0] == doctest::Approx(0.0));
  CHECK(at(30, "goal_s4")[0][0] == doctest::Approx(1.0));
  CHECK(at(30, "goal_s2")[0][0] == doctest::Approx(0.0));
  // The index pad is on (2, 5) in every frame, so string 2 is contacted (at fret 5, or higher
  // where another pad is on it too); the markers show exactly metrics.hpp's contact set.
  const FretSet contacts = detect_contacts(forward_kinematics(hand, p), board, hand);
  CHECK(contacts.fret[1] >= 5);
  for (int s = 1; s <= 6; ++s) {
    const glm::dmat4 m = at(30, ("contact_s" + std::to_string(s)).c_str());
    CHECK(m[0][0] == doctest::Approx(contacts.fret[s - 1] > 0 ? 1.0 : 0.0));
    if (contacts.fret[s - 1] > 0)
      CHECK(glm::length(glm::dvec3(m[3]) -
                        mirror_to_engine(board.goal_point(s, contacts.fret[s - 1]))) < 1e-6);
  }
  const json& extras = a.doc["scenes"][0]["extras"]["frethand"];
  CHECK(extras["frames"] == 40);
  CHECK(extras["strings"] == 6);
  CHECK(extras["goal_markers"].size() == 6);

  // A 7-string neck gets a seventh pair of markers; a note on string 7 lights goal_s7.
  Fretboard seven;
  seven.tuning = {64, 59, 55, 50, 45, 40, 35};
  Score low = two_notes();
  low.tuning = seven.tuning;
  low.notes.push_back(tab_note(7, 3, 0.0, 1.0));
  io::write_gltf((dir / "seven.glb").string(), poses, 40, low, seven, hand);
  const Asset b = load_glb(dir / "seven.glb");
  CHECK(b.doc["scenes"][0]["extras"]["frethand"]["strings"] == 7);
  const glm::dmat4 g7 = world_at(b, 20)[node_named(b, "goal_s7")];
  CHECK(g7[0][0] == doctest::Approx(1.0));
  CHECK(glm::length(glm::dvec3(g7[3]) - mirror_to_engine(seven.goal_point(7, 3))) < 1e-6);
  fs::remove_all(dir);
}

TEST_CASE("BVH: hierarchy under the neck, one MOTION row per frame, continuous Euler channels") {
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  // The wrist turns through x = pi (where Euler angles wrap) and through y = pi/2 (gimbal).
  std::vector<Pose> poses(50, rest_pose());
  for (int k = 0; k < 50; ++k) {
    poses[k][3] = kPi - 0.2 + 0.008 * k;
    poses[k][4] = 1.4 + 0.006 * k;
  }
  std::ostringstream out;
  io::AnimationExportOptions opt;
  opt.naming = SkeletonNaming::ue5;
  io::write_bvh(out, poses, 60, hand, opt);
  std::istringstream in(out.str());
  std::string line;
  int joints = 0, roots = 0;
  std::vector<std::vector<double>> rows;
  bool motion = false;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first == "ROOT") {
      ++roots;
      CHECK(line == "ROOT neck");
    }
    if (first == "JOINT") ++joints;
    if (first == "Frames:") CHECK(line == "Frames: 50");
    if (first == "Frame") {
      motion = true;
      continue;
    }
    if (motion) {
      rows.emplace_back();
      std::istringstream values(line);
      for (double v; values >> v;) rows.back().push_back(v);
    }
  }
  CHECK(roots == 1);
  CHECK(joints == kJointCount);
  CHECK(out.str().find("JOINT hand_l") != std::string::npos);
  REQUIRE(rows.size() == 50);
  for (const auto& r : rows) CHECK(r.size() == 6 + 6 + 3 * (kJointCount - 1));
  // Channel values of neighbouring frames stay close (no +-180 degree wraps).
  double largest_step = 0;
  for (std::size_t k = 1; k < rows.size(); ++k)
    for (std::size_t c = 0; c < rows[k].size(); ++c)
      largest_step = std::max(largest_step, std::abs(rows[k][c] - rows[k - 1][c]));
  CHECK(largest_step < 5.0);
  // The Euler triples still describe the pose: the wrist's equals M R M.
  for (int k : {0, 25, 49}) {
    const Vec3 e(rows[k][9] * kPi / 180, rows[k][10] * kPi / 180, rows[k][11] * kPi / 180);
    const Mat3 want = mirror_to_engine(euler_to_matrix(euler_at(poses[k], 3)));
    const Mat3 got = euler_to_matrix(e);
    for (int c = 0; c < 3; ++c) CHECK(glm::length(got[c] - want[c]) < 1e-5);
  }
}

TEST_CASE("exporters reject malformed input with a clear error") {
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const Fretboard board;
  std::ostringstream out;
  std::vector<Pose> poses(3, rest_pose());
  CHECK_THROWS_AS(io::write_bvh(out, {}, 60, hand), std::invalid_argument);
  CHECK_THROWS_AS(io::write_bvh(out, poses, 0, hand), std::invalid_argument);
  io::AnimationExportOptions cm;
  cm.bvh_units_per_metre = -1;
  CHECK_THROWS_AS(io::write_bvh(out, poses, 60, hand, cm), std::invalid_argument);
  poses[1][17] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(io::write_bvh(out, poses, 60, hand),
                       "write_bvh: pose value 17 of frame 1 is not finite", std::invalid_argument);
  poses[1][17] = 0;
  const fs::path dir = scratch_dir();
  CHECK_THROWS_AS(io::write_gltf((dir / "x.fbx").string(), poses, 60, Score{}, board, hand),
                  std::invalid_argument);
  CHECK_THROWS_AS(
      io::write_gltf((dir / "missing" / "x.gltf").string(), poses, 60, Score{}, board, hand),
      std::runtime_error);
  fs::remove_all(dir);
}

TEST_CASE("skeleton naming tables: every name unique per set, names parse back") {
  for (int n = 0; n < kSkeletonNamingCount; ++n) {
    const auto naming = static_cast<SkeletonNaming>(n);
    std::map<std::string, int> seen;
    for (int j = 0; j < kJointCount; ++j) CHECK(seen[joint_name(j, naming)]++ == 0);
    CHECK(seen.count(kNeckJointName) == 0);
    SkeletonNaming parsed = SkeletonNaming::frethand;
    CHECK(parse_skeleton_naming(skeleton_naming_name(naming), parsed));
    CHECK(parsed == naming);
  }
  SkeletonNaming unchanged = SkeletonNaming::ue5;
  CHECK_FALSE(parse_skeleton_naming("maya", unchanged));
  CHECK(unchanged == SkeletonNaming::ue5);
}
