// The whole network against PyTorch (weights_tool/network.py via weights_tool/fixtures.py),
// fp16/bf16 storage, and the loader's validation of malformed files.
#include "frethand/nn/model.hpp"
#include "nn_fixture.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

using frethand::ForwardError;
using frethand::Inputs;
using frethand::Model;
using frethand::Workspace;
using frethand::nn::Errc;
using frethand::nn::ModelFile;
using nn_test::max_abs_diff;
using nn_test::tensor;

namespace {

Model load(const std::string& name, bool fast = false) {
  auto m = Model::load(nn_test::fixture(name), Model::Options{fast});
  REQUIRE_MESSAGE(m.ok(), name << ": " << m.error().message);
  return std::move(m).value();
}

struct Io {
  ModelFile file;
  std::vector<float> goals, tips, wrist, fingers;
  int batch;
  Inputs inputs(int b) const {
    Inputs in;
    in.goals = goals.data();
    in.tips = tips.empty() ? nullptr : tips.data();
    in.wrist = wrist.empty() ? nullptr : wrist.data();
    in.fingers = fingers.empty() ? nullptr : fingers.data();
    in.batch = b;
    return in;
  }
};

Io io(const std::string& name) {
  Io r{nn_test::open(name), {}, {}, {}, {}, 0};
  r.goals = tensor(r.file, "goals");
  r.batch = static_cast<int>(r.file.find("goals")->shape[0]);
  if (r.file.find("tips")) {
    r.tips = tensor(r.file, "tips");
    r.wrist = tensor(r.file, "wrist");
    r.fingers = tensor(r.file, "fingers");
  }
  return r;
}

std::vector<float> run(const Model& m, const Io& data, int batch) {
  Workspace ws(m, data.batch);
  std::vector<float> out(static_cast<std::size_t>(batch) * m.output_size());
  REQUIRE(m.forward(data.inputs(batch), ws, out.data()));
  return out;
}

std::vector<unsigned char> bytes(const std::string& name) {
  std::ifstream f(nn_test::fixture(name), std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), {});
}

std::uint32_t rd32(const std::vector<unsigned char>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void wr32(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) {
  std::memcpy(b.data() + at, &v, 4);
}

// Recomputes both checksums so that a deliberately broken field is what the reader sees.
void reseal(std::vector<unsigned char>& b) {
  using frethand::nn::crc32;
  std::uint64_t payload;
  std::memcpy(&payload, b.data() + 32, 8);
  wr32(b, 56, crc32(b.data() + payload, b.size() - payload));
  wr32(b, 60, crc32(b.data() + 64, payload - 64, crc32(b.data(), 56)));
}

// Byte offset of a tensor's table entry.
std::size_t entry(const std::vector<unsigned char>& b, const std::string& name) {
  const std::uint32_t table = rd32(b, 24), count = rd32(b, 28);
  for (std::uint32_t i = 0; i < count; ++i)
    if (name == reinterpret_cast<const char*>(b.data() + table + 96 * i)) return table + 96 * i;
  FAIL("no tensor " << name);
  return 0;
}

std::size_t data_offset(const std::vector<unsigned char>& b, const std::string& name) {
  std::uint64_t payload, off;
  std::memcpy(&payload, b.data() + 32, 8);
  std::memcpy(&off, b.data() + entry(b, name) + 72, 8);
  return static_cast<std::size_t>(payload + off);
}

Errc load_error(const std::vector<unsigned char>& b) {
  auto m = Model::load(b.data(), b.size());
  REQUIRE_FALSE(m.ok());
  MESSAGE(frethand::nn::errc_name(m.error().code) << ": " << m.error().message);
  CHECK_FALSE(m.error().message.empty());
  return m.error().code;
}

} // namespace

TEST_CASE("the network matches PyTorch within 1e-5 (Baseline GRU/LSTM, Notes Only)") {
  for (const char* name : {"gru", "lstm", "notes_only"}) {
    const std::string n = name;
    CAPTURE(n);
    const Model m = load("network_" + n + ".fhm");
    const Io data = io("network_" + n + "_io.fhm");
    const std::vector<float> want = tensor(data.file, "expected");
    CHECK(max_abs_diff(run(m, data, data.batch), want) < 1e-5f);
    // Batch 1 takes the mat-vec kernels: hand 0 alone must give the same answer.
    CHECK(max_abs_diff(run(m, data, 1), std::vector<float>(want.begin(), want.begin() + 31)) <
          1e-5f);
    CHECK(m.multiply_adds() > 0);
  }
}

TEST_CASE("fp16 and bf16 weights: exact conversion, documented storage error") {
  // "expected" is PyTorch with the stored (rounded) weights: the runtime must match it to 1e-5.
  // "reference" is the fp32 network: the storage error itself, bounded here for the fixture's
  // random network as 1e-3 (fp16, measured 1.5e-4) and 1e-2 (bf16, measured 1.9e-3) absolute,
  // on outputs of magnitude ~1.
  for (const auto& [suffix, bound] : {std::pair{"_fp16", 1e-3f}, std::pair{"_bf16", 1e-2f}}) {
    const std::string s = suffix;
    CAPTURE(s);
    const Model m = load("network_gru" + s + ".fhm");
    const Io data = io("network_gru" + s + "_io.fhm");
    const std::vector<float> out = run(m, data, data.batch);
    CHECK(max_abs_diff(out, tensor(data.file, "expected")) < 1e-5f);
    const float storage = max_abs_diff(out, tensor(data.file, "reference"));
    MESSAGE(s << " storage error " << storage);
    CHECK(storage < bound);
  }
}

TEST_CASE("half-precision weights in memory: PyTorch's rounding, the storage error") {
  // The fp16 fixture holds the fp32 fixture's tensors as PyTorch rounds them to half precision:
  // float_to_half must give the same bits for every weight.
  const ModelFile f32 = nn_test::open("network_gru.fhm"),
                  f16 = nn_test::open("network_gru_fp16.fhm");
  std::size_t weights = 0;
  for (const frethand::nn::Tensor& t : f32.tensors()) {
    const frethand::nn::Tensor* h = f16.find(t.name);
    REQUIRE(h);
    if (h->dtype != frethand::nn::DType::f16) continue;
    CAPTURE(t.name);
    for (std::size_t i = 0; i < t.count; ++i, ++weights) {
      std::uint16_t bits;
      std::memcpy(&bits, h->data + 2 * i, 2);
      REQUIRE(frethand::nn::float_to_half(t.value(i)) == bits);
    }
  }
  CHECK(weights > 1000);
  // Kept as fp16 in memory (on every kernel set: the nn_* tests), the fp32 file's network stays
  // within the fp16 file's storage bound of the fp32 PyTorch network; the weights take about
  // half the bytes where the kernels convert half precision.
  auto m = Model::load(nn_test::fixture("network_gru.fhm"),
                       Model::Options{false, frethand::nn::WeightStorage::f16});
  REQUIRE(m.ok());
  const Io data = io("network_gru_io.fhm");
  const float storage =
      max_abs_diff(run(m.value(), data, data.batch), tensor(data.file, "expected"));
  MESSAGE("fp16 in memory: storage error " << storage);
  CHECK(storage < 1e-3f);
  CHECK(storage > 0.f);
  const Model full = load("network_gru.fhm");
  if (frethand::nn::kernels().half_weights)
    CHECK(m.value().weight_bytes() < full.weight_bytes() * 6 / 10);
  else
    CHECK(m.value().weight_bytes() == full.weight_bytes());
}

TEST_CASE("fast activations stay close to the exact network") {
  const Model m = load("network_gru.fhm", true);
  const Io data = io("network_gru_io.fhm");
  CHECK(max_abs_diff(run(m, data, data.batch), tensor(data.file, "expected")) < 1e-3f);
}

TEST_CASE("model exposes architecture and clamp limits from the file") {
  const Model m = load("network_gru.fhm");
  const auto& a = m.architecture();
  CHECK(a.baseline());
  CHECK(a.n_goal_frames == 4);
  CHECK(a.n_motion_frames == 5);
  CHECK(a.finger_hidden == 9);
  CHECK(a.rdb_blocks == 2);
  // The limits written by weights_tool (hand.hpp's Table 2 limits through kinematics.py).
  const ModelFile f = nn_test::open("network_gru.fhm");
  CHECK(m.lower() == tensor(f, "limits.lower"));
  CHECK(m.upper() == tensor(f, "limits.upper"));
  REQUIRE(m.lower().size() == 31);
  CHECK(m.lower()[0] == doctest::Approx(-0.15));                            // wrist position x
  CHECK(m.upper()[30] == doctest::Approx(79.0 * 3.14159265358979 / 180.0)); // pinky DIP
}

TEST_CASE("memory loading is zero-copy when aligned and copies when not") {
  const std::vector<unsigned char> b = bytes("network_gru.fhm");
  frethand::nn::AlignedFloats aligned((b.size() + 3) / 4 + 16);
  auto* p = reinterpret_cast<unsigned char*>(aligned.data());
  std::memcpy(p, b.data(), b.size());
  auto view = ModelFile::view(p, b.size());
  REQUIRE(view.ok());
  CHECK_FALSE(view.value().copied());
  const frethand::nn::Tensor* t = view.value().find("decoder.weight");
  REQUIRE(t);
  CHECK(t->data >= p);
  CHECK(t->data < p + b.size());
  CHECK(t->f32() == reinterpret_cast<const float*>(t->data));
  std::memmove(p + 1, p, b.size()); // now misaligned by one byte
  auto copy = ModelFile::view(p + 1, b.size());
  REQUIRE(copy.ok());
  CHECK(copy.value().copied());
  CHECK(reinterpret_cast<std::uintptr_t>(copy.value().find("decoder.weight")->data) % 64 == 0);
}

TEST_CASE("malformed files give an error code and message") {
  const std::vector<unsigned char> good = bytes("network_gru.fhm");
  REQUIRE(Model::load(good.data(), good.size()).ok());

  SUBCASE("missing file") {
    auto m = Model::load(nn_test::fixture("no_such_file.fhm"));
    REQUIRE_FALSE(m.ok());
    CHECK(m.error().code == Errc::io);
  }
  SUBCASE("every truncation") {
    for (std::size_t n : {std::size_t{0}, std::size_t{10}, std::size_t{63}, std::size_t{64},
                          std::size_t{200}, good.size() / 2, good.size() - 1}) {
      auto m = Model::load(good.data(), n);
      REQUIRE_FALSE(m.ok());
      CHECK(m.error().code == Errc::truncated);
    }
  }
  SUBCASE("magic") {
    auto b = good;
    b[0] = 'X';
    CHECK(load_error(b) == Errc::bad_magic);
  }
  SUBCASE("version") {
    auto b = good;
    wr32(b, 8, 2);
    CHECK(load_error(b) == Errc::bad_version);
  }
  SUBCASE("corrupt payload byte") {
    auto b = good;
    b[b.size() - 100] ^= 0x40;
    CHECK(load_error(b) == Errc::bad_checksum);
  }
  SUBCASE("corrupt table byte") {
    auto b = good;
    b[entry(b, "decoder.bias") + 60] ^= 1;
    CHECK(load_error(b) == Errc::bad_checksum);
  }
  SUBCASE("tensor past the payload end") {
    auto b = good;
    wr32(b, entry(b, "decoder.bias") + 72, 0x7fffffc0u);
    reseal(b);
    CHECK(load_error(b) == Errc::bad_tensor);
  }
  SUBCASE("nbytes disagrees with the shape") {
    auto b = good;
    wr32(b, entry(b, "decoder.bias") + 56, 30);
    reseal(b);
    CHECK(load_error(b) == Errc::bad_tensor);
  }
  SUBCASE("unknown dtype") {
    auto b = good;
    wr32(b, entry(b, "decoder.bias") + 48, 7);
    reseal(b);
    CHECK(load_error(b) == Errc::bad_tensor);
  }
  SUBCASE("architecture field out of range") {
    auto b = good;
    wr32(b, 64 + 4 * 1, 9); // cell
    reseal(b);
    CHECK(load_error(b) == Errc::bad_architecture);
    wr32(b, 64 + 4 * 1, 0);
    wr32(b, 64 + 4 * 14, 0); // rnn_layers = 0 in a Baseline
    reseal(b);
    CHECK(load_error(b) == Errc::bad_architecture);
  }
  SUBCASE("architecture and tensors disagree") {
    auto b = good;
    wr32(b, 64 + 4 * 11, rd32(b, 64 + 4 * 11) + 1); // goal_width2
    reseal(b);
    CHECK(load_error(b) == Errc::shape_mismatch);
  }
  SUBCASE("missing tensor") {
    auto b = good;
    b[entry(b, "decoder.bias") + 1] = 'x'; // renamed: "dxcoder.bias"
    reseal(b);
    CHECK(load_error(b) == Errc::missing_tensor);
  }
  SUBCASE("unexpected tensor") {
    // A Baseline file relabelled Notes Only still holds the pose branches' tensors.
    auto b = good;
    wr32(b, 64, 1); // variant = Notes Only
    for (int i : {4, 6, 7, 8, 12, 13, 14, 15, 16, 17, 18}) wr32(b, 64 + 4 * i, 0);
    reseal(b);
    CHECK(load_error(b) == Errc::unexpected_tensor);
  }
  SUBCASE("non-finite weight") {
    auto b = good;
    const std::uint32_t nan = 0x7fc00000u;
    wr32(b, data_offset(b, "goal.0.weight") + 8, nan);
    reseal(b);
    CHECK(load_error(b) == Errc::bad_value);
  }
  SUBCASE("non-positive std") {
    auto b = good;
    float minus = -1.f;
    std::uint32_t bits;
    std::memcpy(&bits, &minus, 4);
    wr32(b, data_offset(b, "norm.out_std"), bits);
    reseal(b);
    CHECK(load_error(b) == Errc::bad_value);
  }
  SUBCASE("trailing bytes") {
    auto b = good;
    b.push_back(0);
    CHECK(load_error(b) == Errc::bad_header);
  }
  SUBCASE("a tensor container is not a network") {
    const std::vector<unsigned char> b = bytes("dense.fhm");
    CHECK(load_error(b) == Errc::bad_architecture);
  }
}

TEST_CASE("architecture fields: one table reads them, writes them back and words the errors") {
  const ModelFile file = nn_test::open("network_gru.fhm");
  auto a = frethand::Architecture::parse(file.arch());
  REQUIRE(a.ok());
  std::vector<std::uint32_t> full = file.arch();
  full.resize(frethand::Architecture::field_count); // the fixture predates goal_encoding
  const auto fields = a.value().fields();
  CHECK(std::vector<std::uint32_t>(fields.begin(), fields.end()) == full);
  CHECK(fields.size() == std::size(frethand::kArchFields));
  std::vector<std::uint32_t> f = full;
  const auto message = [&] {
    auto r = frethand::Architecture::parse(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().code == Errc::bad_architecture);
    return r.error().message;
  };
  f[frethand::Architecture::index_of("cell")] = 9;
  CHECK(message() == "cell 9, allowed 0..1 (0 GRU, 1 LSTM)");
  f = full;
  f[frethand::Architecture::index_of("n_goal_frames")] = 2000;
  CHECK(message() == "n_goal_frames 2000, allowed 1..1024");
  f = full;
  f[frethand::Architecture::index_of("variant")] = 1; // Notes Only: no pose branches
  CHECK(message() == "n_motion_frames 5, allowed 0..0 for Notes Only");
  f = full;
  f[frethand::Architecture::index_of("rdb_blocks")] = 0;
  CHECK(message().find("without RDB blocks") != std::string::npos);
  f = full;
  f.pop_back(); // a file from before goal_encoding: the paper's string encoding
  auto paper = frethand::Architecture::parse(f);
  REQUIRE(paper.ok());
  CHECK(paper.value().goal_encoding == frethand::GoalEncoding::strings);
  f.pop_back();
  CHECK(message() == "network files have 22 or 23 architecture fields, this one has 21");
}

TEST_CASE("forward rejects misuse without touching the output") {
  const Model m = load("network_gru.fhm");
  const Model other = load("network_gru.fhm");
  const Io data = io("network_gru_io.fhm");
  Workspace ws(m, 2);
  Workspace foreign(other, 2);
  std::vector<float> out(31 * 4, 7.f);
  CHECK(m.forward(data.inputs(3), ws, out.data()).error == ForwardError::bad_batch); // capacity
  CHECK(m.forward(data.inputs(0), ws, out.data()).error == ForwardError::bad_batch);
  CHECK(m.forward(data.inputs(1), foreign, out.data()).error == ForwardError::foreign_workspace);
  Inputs no_tips = data.inputs(1);
  no_tips.tips = nullptr;
  CHECK(m.forward(no_tips, ws, out.data()).error == ForwardError::missing_input);
  CHECK(m.forward(data.inputs(1), ws, nullptr).error == ForwardError::missing_input);
  CHECK(out[0] == 7.f);
  CHECK(m.forward(data.inputs(2), ws, out.data()));
}

TEST_CASE("an output that is not finite is reported, not passed on silently") {
  const std::vector<unsigned char> b = nn_test::with_overflowing_output(bytes("network_gru.fhm"));
  auto loaded = Model::load(b.data(), b.size()); // every weight is finite: the file is valid
  REQUIRE_MESSAGE(loaded.ok(), loaded.error().message);
  const Model& m = loaded.value();
  const Io data = io("network_gru_io.fhm");
  Workspace ws(m, data.batch);
  std::vector<float> out(static_cast<std::size_t>(data.batch) * m.output_size());
  const frethand::ForwardStatus s = m.forward(data.inputs(data.batch), ws, out.data());
  CHECK_FALSE(s);
  CHECK(s.error == ForwardError::non_finite_output);
  CHECK(std::string(s.message()).find("not finite") != std::string::npos);
  CHECK(std::isinf(out[0]));
}
