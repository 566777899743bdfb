#pragma once
// The fretting-hand network of Canales & Jörg 2025 (§5.2-5.3, Figure 6), Baseline and Notes
// Only, with every size read from the model file (docs/model_format.md §3, §6):
//   goals x1   -> FC -> FC                                  --+
//   tips x2    -> FC -> FC                        (Baseline)   |
//   wrist x3   -> RNN (L layers, N_m frames) -> flatten -> FC  +-> concat -> RDB x n -> FC -> 31
//   fingers x4 -> RNN (L layers, N_m frames) -> flatten -> FC --+
// Output: the 31-value pose (docs/architecture.md §3), de-normalised, NOT clamped; the clamp
// limits of the file (paper Table 2) are exposed by lower() / upper().
//
// Real-time use: Model is immutable after load and can be shared between threads; each thread
// or group of hands owns a Workspace sized at creation. forward() neither allocates, locks nor
// throws.
#include "frethand/nn/gru.hpp"
#include "frethand/nn/lstm.hpp"
#include "frethand/nn/model_file.hpp"
#include "frethand/nn/rdb.hpp"
#include "frethand/plan/goals.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

namespace frethand {

// Where an architecture field's range applies; elsewhere the field must be 0 (Notes Only has no
// pose branches, a network without RDB blocks no block sizes).
enum class ArchFieldScope : std::uint8_t { always, baseline, rdb_blocks };

// One architecture field of a network file (docs/model_format.md §3).
struct ArchField {
  const char* name;
  ArchFieldScope scope;
  std::uint32_t min, max;  // the allowed range where `scope` holds
  std::uint32_t reference; // the reference configuration (paper Figure 6; weights_tool's defaults)
  const char* values;      // what enumerated values mean, for messages ("" for sizes)
};

// The architecture fields in file order, one row each: X(name, member type, scope, min, max,
// reference, values). Architecture's members, the reader and its messages, `frethand constants`
// and through it weights_tool's writer all come from this table.
#define FRETHAND_ARCH_FIELDS(X)                                                                    \
  X(variant, Variant, always, 0, 1, 0, "0 Baseline, 1 Notes Only")                                 \
  X(cell, Cell, always, 0, 1, 0, "0 GRU, 1 LSTM")                                                  \
  X(activation, nn::Activation, always, 0, 3, 0, "0 ReLU, 1 ELU, 2 tanh, 3 sigmoid")               \
  X(n_goal_frames, int, always, 1, 1024, 30, "")                                                   \
  X(n_motion_frames, int, baseline, 1, 1024, 30, "")                                               \
  X(goal_features, int, always, 2, 32, kGoalFeaturesPerFrame, "")                                  \
  X(tip_features, int, baseline, kFingertipCoords, kFingertipCoords, kFingertipCoords, "")         \
  X(wrist_features, int, baseline, kWristDofs, kWristDofs, kWristDofs, "")                         \
  X(finger_features, int, baseline, kFingerDofs, kFingerDofs, kFingerDofs, "")                     \
  X(output_size, int, always, kPoseSize, kPoseSize, kPoseSize, "")                                 \
  X(goal_width1, int, always, 1, 4096, 128, "")                                                    \
  X(goal_width2, int, always, 1, 4096, 64, "")                                                     \
  X(tip_width1, int, baseline, 1, 4096, 32, "")                                                    \
  X(tip_width2, int, baseline, 1, 4096, 32, "")                                                    \
  X(rnn_layers, int, baseline, 1, 8, 3, "")                                                        \
  X(wrist_hidden, int, baseline, 1, 4096, kWristDofs, "")                                          \
  X(wrist_width, int, baseline, 1, 4096, 32, "")                                                   \
  X(finger_hidden, int, baseline, 1, 4096, kFingerDofs, "")                                        \
  X(finger_width, int, baseline, 1, 4096, 64, "")                                                  \
  X(rdb_blocks, int, always, 0, 8, 2, "")                                                          \
  X(rdb_layers, int, rdb_blocks, 1, 16, 3, "")                                                     \
  X(rdb_growth, int, rdb_blocks, 1, 4096, 16, "")                                                  \
  X(goal_encoding, GoalEncoding, always, 0, 1, 0, "0 strings, 1 fingers")

#define FRETHAND_ARCH_ROW(name, type, scope, min, max, reference, values)                          \
  ArchField{#name, ArchFieldScope::scope, min, max, reference, values},
inline constexpr ArchField kArchFields[] = {FRETHAND_ARCH_FIELDS(FRETHAND_ARCH_ROW)};
#undef FRETHAND_ARCH_ROW

struct Architecture {
  enum class Variant : std::uint32_t { baseline = 0, notes_only = 1 };
  enum class Cell : std::uint32_t { gru = 0, lstm = 1 };
  // The last field, goal_encoding, came later: files without it have the paper's string
  // encoding.
  static constexpr std::size_t field_count = std::size(kArchFields),
                               paper_field_count = field_count - 1;

#define FRETHAND_ARCH_MEMBER(name, type, ...) type name{};
  FRETHAND_ARCH_FIELDS(FRETHAND_ARCH_MEMBER)
#undef FRETHAND_ARCH_MEMBER

  bool baseline() const { return variant == Variant::baseline; }
  int goal_inputs() const { return n_goal_frames * goal_features; }
  int concat_width() const {
    return baseline() ? goal_width2 + tip_width2 + wrist_width + finger_width : goal_width2;
  }

  // The fields as the file stores them, in file order.
  std::array<std::uint32_t, field_count> fields() const {
    std::array<std::uint32_t, field_count> f{};
    std::size_t i = 0;
#define FRETHAND_ARCH_WRITE(name, ...) f[i++] = static_cast<std::uint32_t>(name);
    FRETHAND_ARCH_FIELDS(FRETHAND_ARCH_WRITE)
#undef FRETHAND_ARCH_WRITE
    return f;
  }

  // Why field i cannot hold v in an architecture of this variant and RDB count ("" if it can).
  static std::string field_error(std::size_t i, std::uint32_t v, bool is_baseline,
                                 bool has_blocks) {
    const ArchField& d = kArchFields[i];
    const bool applies = d.scope == ArchFieldScope::always ||
                         (d.scope == ArchFieldScope::baseline && is_baseline) ||
                         (d.scope == ArchFieldScope::rdb_blocks && has_blocks);
    const std::uint32_t lo = applies ? d.min : 0, hi = applies ? d.max : 0;
    if (v >= lo && v <= hi) return {};
    std::string m = std::string(d.name) + " " + std::to_string(v) + ", allowed " +
                    std::to_string(lo) + ".." + std::to_string(hi);
    if (*d.values) m += std::string(" (") + d.values + ")";
    if (!applies)
      m += d.scope == ArchFieldScope::baseline ? " for Notes Only" : " without RDB blocks";
    return m;
  }

  static nn::Result<Architecture> parse(const std::vector<std::uint32_t>& f) {
    auto fail = [](const std::string& m) { return nn::Error{nn::Errc::bad_architecture, m}; };
    if (f.size() != field_count && f.size() != paper_field_count)
      return fail("network files have " + std::to_string(paper_field_count) + " or " +
                  std::to_string(field_count) + " architecture fields, this one has " +
                  std::to_string(f.size()));
    std::array<std::uint32_t, field_count> v{}; // a field the file does not have reads as 0
    std::copy(f.begin(), f.end(), v.begin());
    // Fields are checked in file order: variant and rdb_blocks come before what they decide.
    const bool base = v[0] == static_cast<std::uint32_t>(Variant::baseline);
    const bool blocks = v[index_of("rdb_blocks")] > 0;
    for (std::size_t i = 0; i < field_count; ++i)
      if (std::string e = field_error(i, v[i], base, blocks); !e.empty()) return fail(e);
    Architecture a;
    std::size_t i = 0;
#define FRETHAND_ARCH_READ(name, type, ...) a.name = static_cast<type>(v[i++]);
    FRETHAND_ARCH_FIELDS(FRETHAND_ARCH_READ)
#undef FRETHAND_ARCH_READ
    if (a.goal_encoding == GoalEncoding::strings && a.goal_features % 2)
      return fail("goal_features must be even (x, z per string)");
    if (a.goal_encoding == GoalEncoding::fingers && a.goal_features != kFingerGoalFeaturesPerFrame)
      return fail("goal_features = " + std::to_string(a.goal_features) +
                  ", the finger goal encoding has " + std::to_string(kFingerGoalFeaturesPerFrame));
    return a;
  }

  // Index of a field in the file (field_count if there is none of that name).
  static constexpr std::size_t index_of(std::string_view name) {
    std::size_t i = 0;
    while (i < field_count && std::string_view(kArchFields[i].name) != name) ++i;
    return i;
  }
};
static_assert(Architecture::index_of("variant") == 0 &&
                  Architecture::index_of("rdb_blocks") < Architecture::index_of("rdb_layers"),
              "parse() reads variant and rdb_blocks before the fields they scope");

// One frame for `batch` hands, batch first, row-major float32 (docs/model_format.md §6):
// goals [batch, N_g, goal_features] for frames t..t+N_g-1; tips [batch, 12] (index..pinky
// fingertips at t-1); wrist [batch, N_m, 6] and fingers [batch, N_m, 25], frame 0 = t-N_m
// (oldest), frame N_m-1 = t-1. Notes Only reads goals only.
struct Inputs {
  const float* goals = nullptr;
  const float* tips = nullptr;
  const float* wrist = nullptr;
  const float* fingers = nullptr;
  int batch = 1;
};

// Why a forward pass gave no usable output. Reported by value: no exception, no allocation.
enum class ForwardError : std::uint8_t {
  none,
  foreign_workspace, // the workspace belongs to another Model (or this one was moved)
  bad_batch,         // batch outside 1..the workspace's capacity
  missing_input,     // the output or an input the variant reads is null
  non_finite_output, // an output is NaN or infinite (weights that overflow float32)
};

inline const char* forward_error_text(ForwardError e) {
  switch (e) {
  case ForwardError::none: return "ok";
  case ForwardError::foreign_workspace: return "the workspace belongs to another model";
  case ForwardError::bad_batch: return "batch outside 1..the workspace's capacity";
  case ForwardError::missing_input: return "an input or the output is null";
  case ForwardError::non_finite_output: return "the network's output is not finite";
  }
  return "unknown";
}

// What Model::forward returns: true when the output is usable.
struct [[nodiscard]] ForwardStatus {
  ForwardError error = ForwardError::none;
  explicit operator bool() const noexcept { return error == ForwardError::none; }
  const char* message() const noexcept { return forward_error_text(error); }
};

class Model;

struct ModelOptions {
  bool fast_activations = false; // approximations of nn/activations.hpp (documented errors)
  // Weights kept as fp32, or as IEEE half precision (half the bytes streamed per frame, summed in
  // fp32; docs/architecture.md §5 gives its accuracy cost). Biases and statistics stay fp32.
  nn::WeightStorage weights = nn::WeightStorage::f32;
};

// Preallocated buffers for up to `capacity` hands of one model. It is tied to that Model
// object: after the Model is moved, forward() with this workspace returns false.
class Workspace {
public:
  Workspace(const Model& model, int capacity);
  int capacity() const { return capacity_; }

private:
  friend class Model;
  const Model* model_ = nullptr;
  int capacity_ = 0;
  nn::AlignedFloats buf_;
  std::vector<int> nz_; // non-zero inputs of one hand (goal layer, RDB layers)
};

class Model {
public:
  using Options = ModelOptions;

  static nn::Result<Model> load(const std::string& path, Options options = {}) {
    nn::Result<nn::ModelFile> file = nn::ModelFile::read(path);
    if (!file) return file.error();
    return from_file(file.value(), options);
  }
  // From memory (plugins, embedded data). The bytes may be released once this returns.
  static nn::Result<Model> load(const void* data, std::size_t size, Options options = {}) {
    nn::Result<nn::ModelFile> file = nn::ModelFile::view(data, size);
    if (!file) return file.error();
    return from_file(file.value(), options);
  }
  static nn::Result<Model> from_file(const nn::ModelFile& file, Options options = {}) {
    nn::Result<Architecture> arch = Architecture::parse(file.arch());
    if (!arch) return arch.error();
    Model m;
    m.arch_ = arch.value();
    m.options_ = options;
    if (nn::Error e = m.build(file); e.code != nn::Errc::ok) return e;
    return m;
  }

  const Architecture& architecture() const { return arch_; }
  // Clamp limits (31 values each, metres and radians), from the file's limits.lower/upper.
  const std::vector<float>& lower() const { return lower_; }
  const std::vector<float>& upper() const { return upper_; }
  int output_size() const { return arch_.output_size; }
  // Multiply-adds of the dense and recurrent products per frame of one hand.
  std::size_t multiply_adds() const { return macs_; }
  // Bytes of the packed weights and biases that one frame reads (padding included).
  std::size_t weight_bytes() const { return weight_bytes_; }
  const Options& options() const { return options_; }

  // out: [batch, output_size]. Misuse (a workspace of another model, batch outside 1..capacity,
  // a null pointer) computes nothing; an output that is not finite is written and reported.
  ForwardStatus forward(const Inputs& in, Workspace& ws, float* out) const noexcept {
    if (ws.model_ != this) return {ForwardError::foreign_workspace};
    if (in.batch < 1 || in.batch > ws.capacity_) return {ForwardError::bad_batch};
    if (!out || !in.goals || (arch_.baseline() && (!in.tips || !in.wrist || !in.fingers)))
      return {ForwardError::missing_input};
    const int B = in.batch;
    float* w = ws.buf_.data();
    const Plan p = plan(ws.capacity_);
    const bool fast = options_.fast_activations;
    const nn::Activation act = arch_.activation;
    float* block = w + p.block;
    const int ld = block_rows_;

    // The goal normalisation is folded into goal0_ (build()): the raw goal features go in.
    if (B == 1) // a frame's goals are mostly zero (one note: 2 of 12 features per frame)
      goal0_.forward_sparse(in.goals, ws.nz_.data(), w + p.hidden, &act, fast);
    else
      goal0_.forward(in.goals, arch_.goal_inputs(), B, w + p.hidden, hidden_rows_, &act, fast);
    goal1_.forward(w + p.hidden, hidden_rows_, B, block + seg_[0], ld, &act, fast);
    if (arch_.baseline()) {
      normalise(in.tips, B, tip_mean_, tip_std_, w + p.tip_in);
      tip0_.forward(w + p.tip_in, arch_.tip_features, B, w + p.hidden, hidden_rows_, &act, fast);
      tip1_.forward(w + p.hidden, hidden_rows_, B, block + seg_[1], ld, &act, fast);
      const int nm = arch_.n_motion_frames;
      normalise(in.wrist, B, wrist_mean_, wrist_std_, w + p.wrist_in);
      normalise(in.fingers, B, finger_mean_, finger_std_, w + p.finger_in);
      // The two stacks are independent: run in lockstep, one hides the other's latency.
      std::pair<const float*, const float*> seq;
      if (arch_.cell == Architecture::Cell::gru)
        seq = nn::Gru::forward_pair(wrist_gru_, w + p.wrist_in, w + p.wrist_rnn, finger_gru_,
                                    w + p.finger_in, w + p.finger_rnn, B, fast);
      else
        seq = nn::Lstm::forward_pair(wrist_lstm_, w + p.wrist_in, w + p.wrist_rnn, finger_lstm_,
                                     w + p.finger_in, w + p.finger_rnn, B, fast);
      const float *wseq = seq.first, *fseq = seq.second;
      // Flatten without the per-frame padding: at batch 1 the FC streams its weights once per
      // frame, and padded columns would be a quarter (finger) to a half (wrist) of them.
      flatten(wseq, B, nm, arch_.wrist_hidden, w + p.wrist_flat);
      flatten(fseq, B, nm, arch_.finger_hidden, w + p.finger_flat);
      wrist_fc_.forward(w + p.wrist_flat, nm * arch_.wrist_hidden, B, block + seg_[2], ld, &act,
                        fast);
      finger_fc_.forward(w + p.finger_flat, nm * arch_.finger_hidden, B, block + seg_[3], ld, &act,
                         fast);
    }
    for (const nn::ResidualDenseBlock& r : rdb_)
      r.forward(block, ld, B, act, fast, w + p.scratch, ws.nz_.data());
    decoder_.forward(block, ld, B, w + p.out, decoder_.out_rows(), nullptr, fast);
    const int n = arch_.output_size;
    std::uint32_t special = 0; // exponent bits all set in some output: NaN or infinity
    for (int b = 0; b < B; ++b)
      for (int i = 0; i < n; ++i) {
        const float v =
            w[p.out + static_cast<std::size_t>(b) * decoder_.out_rows() + i] * out_std_[i] +
            out_mean_[i];
        out[b * n + i] = v;
        std::uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        special |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
      }
    // A bit test rather than std::isfinite, which -ffast-math builds may fold away.
    return special ? ForwardStatus{ForwardError::non_finite_output} : ForwardStatus{};
  }

private:
  friend class Workspace;

  struct Plan {
    std::size_t tip_in, wrist_in, finger_in, hidden, wrist_rnn, finger_rnn, wrist_flat, finger_flat,
        block, scratch, out, end;
  };
  Plan plan(int capacity) const {
    const std::size_t B = static_cast<std::size_t>(capacity);
    std::size_t at = 0;
    auto take = [&](std::size_t floats) {
      const std::size_t here = at;
      at += (floats + 15) / 16 * 16; // keep every buffer 64-byte aligned
      return here;
    };
    Plan p{};
    p.tip_in = take(B * arch_.tip_features);
    p.wrist_in = take(B * arch_.n_motion_frames * arch_.wrist_features);
    p.finger_in = take(B * arch_.n_motion_frames * arch_.finger_features);
    p.hidden = take(B * hidden_rows_);
    p.wrist_rnn = take(rnn_floats(true, capacity));
    p.finger_rnn = take(rnn_floats(false, capacity));
    p.wrist_flat = take(B * arch_.n_motion_frames * arch_.wrist_hidden);
    p.finger_flat = take(B * arch_.n_motion_frames * arch_.finger_hidden);
    p.block = take(B * block_rows_);
    p.scratch = take(B * f_.rows);
    p.out = take(B * decoder_.out_rows());
    p.end = at;
    return p;
  }
  std::size_t rnn_floats(bool wrist, int batch) const {
    if (!arch_.baseline()) return 0;
    if (arch_.cell == Architecture::Cell::gru)
      return (wrist ? wrist_gru_ : finger_gru_).workspace_floats(batch);
    return (wrist ? wrist_lstm_ : finger_lstm_).workspace_floats(batch);
  }

  // dst = (src - mean) / std for each hand, as PyTorch computes it; mean and std are repeated
  // per frame at load (expand) so that this is one vectorisable loop per hand.
  static void normalise(const float* src, int batch, const std::vector<float>& mean,
                        const std::vector<float>& std, float* dst) noexcept {
    const std::size_t n = mean.size();
    const float* m = mean.data();
    const float* s = std.data();
    for (int b = 0; b < batch; ++b, src += n, dst += n)
      for (std::size_t i = 0; i < n; ++i) dst[i] = (src[i] - m[i]) / s[i];
  }
  static void expand(std::vector<float>& v, int frames) {
    std::vector<float> e;
    for (int t = 0; t < frames; ++t) e.insert(e.end(), v.begin(), v.end());
    v = std::move(e);
  }

  // Hands out the file's tensors by name and shape as fp32 and remembers the first error.
  class Tensors {
  public:
    explicit Tensors(const nn::ModelFile& f) : file_(f) {}
    std::vector<float> get(const std::string& name, const std::vector<std::uint32_t>& shape) {
      used_.push_back(name);
      const nn::Tensor* t = file_.find(name);
      if (!t) {
        if (error.code != nn::Errc::missing_tensor)
          error = {nn::Errc::missing_tensor, "tensor " + name + " is missing"};
        return {};
      }
      if (error.code != nn::Errc::ok) return {};
      bool same = t->rank == static_cast<int>(shape.size());
      for (std::size_t i = 0; same && i < shape.size(); ++i) same = t->shape[i] == shape[i];
      if (!same) {
        std::string want;
        for (std::uint32_t d : shape) want += (want.empty() ? "" : ", ") + std::to_string(d);
        error = {nn::Errc::shape_mismatch, name + " has shape " + t->shape_string() +
                                               ", the architecture needs [" + want + "]"};
        return {};
      }
      return t->to_vector();
    }
    // Every tensor of the file must have been asked for. Priority: a missing tensor, then an
    // unexpected one (a tensor of another architecture explains a shape mismatch), then shapes.
    void finish() {
      if (error.code == nn::Errc::missing_tensor) return;
      for (const nn::Tensor& t : file_.tensors())
        if (std::find(used_.begin(), used_.end(), t.name) == used_.end()) {
          error = {nn::Errc::unexpected_tensor,
                   "tensor " + t.name + " is not part of this architecture"};
          return;
        }
    }
    bool ok() const { return error.code == nn::Errc::ok; }
    nn::Error error;

  private:
    const nn::ModelFile& file_;
    std::vector<std::string> used_;
  };

  static std::uint32_t u(int v) { return static_cast<std::uint32_t>(v); }

  template <class Stack>
  Stack recurrent(Tensors& t, const std::string& prefix, int features, int hidden, int layers,
                  int steps) const {
    const std::uint32_t g = Stack::gates * u(hidden);
    std::vector<std::vector<float>> keep;
    for (int l = 0; l < layers; ++l) {
      const std::string k = std::to_string(l);
      keep.push_back(t.get(prefix + "weight_ih_l" + k, {g, u(l == 0 ? features : hidden)}));
      keep.push_back(t.get(prefix + "weight_hh_l" + k, {g, u(hidden)}));
      keep.push_back(t.get(prefix + "bias_ih_l" + k, {g}));
      keep.push_back(t.get(prefix + "bias_hh_l" + k, {g}));
    }
    if (!t.ok()) return Stack();
    std::vector<nn::RecurrentLayerWeights> w;
    for (int l = 0; l < layers; ++l)
      w.push_back({keep[4 * l].data(), keep[4 * l + 1].data(), keep[4 * l + 2].data(),
                   keep[4 * l + 3].data()});
    return Stack(features, hidden, steps, w, options_.weights);
  }

  nn::Dense dense(Tensors& t, const std::string& prefix, int out, const nn::Layout& in) const {
    const std::vector<float> w = t.get(prefix + "weight", {u(out), u(in.size())});
    const std::vector<float> b = t.get(prefix + "bias", {u(out)});
    if (!t.ok()) return nn::Dense();
    return nn::Dense(w.data(), b.data(), out, in, options_.weights);
  }

  // The first goal layer with the goal normalisation folded in (exact algebra, in double):
  // W'[:, c] = W[:, c] / std_c, b' = b - W' mean. Normalised, a zero goal feature would become
  // -mean / std and the mostly-zero goal window (docs/architecture.md §5) would be dense; raw, it
  // stays sparse.
  nn::Dense goal_input_layer(Tensors& t) const {
    const Architecture& a = arch_;
    const int n = a.goal_inputs();
    std::vector<float> w = t.get("goal.0.weight", {u(a.goal_width1), u(n)});
    std::vector<float> b = t.get("goal.0.bias", {u(a.goal_width1)});
    if (!t.ok() || goal_std_.size() != static_cast<std::size_t>(a.goal_features))
      return nn::Dense();
    for (int r = 0; r < a.goal_width1; ++r) {
      double bias = b[static_cast<std::size_t>(r)];
      for (int c = 0; c < n; ++c) {
        const std::size_t f = static_cast<std::size_t>(c % a.goal_features);
        float& wc = w[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) +
                      static_cast<std::size_t>(c)];
        const double folded =
            goal_std_[f] > 0.f ? double(wc) / goal_std_[f] : 0.0; // else: build() rejects the file
        bias -= folded * goal_mean_[f];
        wc = static_cast<float>(folded);
      }
      b[static_cast<std::size_t>(r)] = static_cast<float>(bias);
    }
    return nn::Dense(w.data(), b.data(), a.goal_width1, nn::Layout::dense(n, false),
                     options_.weights);
  }

  // norm.<part>_mean and norm.<part>_std, n values each.
  static void stats(Tensors& t, const std::string& part, int n, std::vector<float>& mean,
                    std::vector<float>& std) {
    mean = t.get("norm." + part + "_mean", {u(n)});
    std = t.get("norm." + part + "_std", {u(n)});
  }

  nn::Error build(const nn::ModelFile& file) {
    using nn::Layout;
    const Architecture& a = arch_;
    Tensors t(file);
    stats(t, "goal", a.goal_features, goal_mean_, goal_std_);
    stats(t, "out", a.output_size, out_mean_, out_std_);
    lower_ = t.get("limits.lower", {u(a.output_size)});
    upper_ = t.get("limits.upper", {u(a.output_size)});
    goal0_ = goal_input_layer(t);
    goal1_ = dense(t, "goal.1.", a.goal_width2, Layout::dense(a.goal_width1));
    hidden_rows_ = goal0_.out_rows();
    f_ = Layout::dense(a.goal_width2);
    seg_[0] = 0;
    if (a.baseline()) {
      stats(t, "tip", a.tip_features, tip_mean_, tip_std_);
      stats(t, "wrist", a.wrist_features, wrist_mean_, wrist_std_);
      stats(t, "finger", a.finger_features, finger_mean_, finger_std_);
      tip0_ = dense(t, "tip.0.", a.tip_width1, Layout::dense(a.tip_features, false));
      tip1_ = dense(t, "tip.1.", a.tip_width2, Layout::dense(a.tip_width1));
      hidden_rows_ = std::max(hidden_rows_, tip0_.out_rows());
      const int nm = a.n_motion_frames, L = a.rnn_layers;
      if (a.cell == Architecture::Cell::gru) {
        wrist_gru_ = recurrent<nn::Gru>(t, "wrist.rnn.", a.wrist_features, a.wrist_hidden, L, nm);
        finger_gru_ =
            recurrent<nn::Gru>(t, "finger.rnn.", a.finger_features, a.finger_hidden, L, nm);
      } else {
        wrist_lstm_ = recurrent<nn::Lstm>(t, "wrist.rnn.", a.wrist_features, a.wrist_hidden, L, nm);
        finger_lstm_ =
            recurrent<nn::Lstm>(t, "finger.rnn.", a.finger_features, a.finger_hidden, L, nm);
      }
      wrist_fc_ = dense(t, "wrist.fc.", a.wrist_width, Layout::dense(nm * a.wrist_hidden, false));
      finger_fc_ =
          dense(t, "finger.fc.", a.finger_width, Layout::dense(nm * a.finger_hidden, false));
      // The concatenation [goal, tip, wrist, finger], each part at a packet boundary.
      const int parts[] = {a.tip_width2, a.wrist_width, a.finger_width};
      for (int i = 0; i < 3; ++i) {
        seg_[i + 1] = nn::simd::padded(f_.rows);
        f_ = f_.then(Layout::dense(parts[i]));
      }
    }
    block_rows_ = f_.rows;
    for (int d = 0; d < a.rdb_blocks; ++d) {
      const std::string p = "rdb." + std::to_string(d) + ".";
      std::vector<std::vector<float>> keep;
      std::vector<const float*> w, b;
      const int g0 = a.concat_width(), G = a.rdb_growth, C = a.rdb_layers;
      for (int c = 0; c < C; ++c) {
        const std::string q = p + "layers." + std::to_string(c) + ".";
        keep.push_back(t.get(q + "weight", {u(G), u(g0 + c * G)}));
        keep.push_back(t.get(q + "bias", {u(G)}));
      }
      keep.push_back(t.get(p + "fuse.weight", {u(g0), u(g0 + C * G)}));
      keep.push_back(t.get(p + "fuse.bias", {u(g0)}));
      if (!t.ok()) continue; // keep asking, so that finish() sees every name
      for (int c = 0; c < C; ++c) {
        w.push_back(keep[2 * c].data());
        b.push_back(keep[2 * c + 1].data());
      }
      rdb_.emplace_back(f_, G, w, b, keep[2 * C].data(), keep[2 * C + 1].data(), options_.weights);
      block_rows_ = rdb_.back().rows();
    }
    decoder_ = dense(t, "decoder.", a.output_size, f_);
    t.finish();
    if (!t.ok()) return t.error;
    for (const std::vector<float>* s :
         {&goal_std_, &tip_std_, &wrist_std_, &finger_std_, &out_std_})
      for (float v : *s)
        if (!(v > 0.f)) return {nn::Errc::bad_value, "a normalisation std is not positive"};
    for (int i = 0; i < a.output_size; ++i)
      if (lower_[i] > upper_[i])
        return {nn::Errc::bad_value, "limits.lower[" + std::to_string(i) + "] > limits.upper"};
    for (std::vector<float>* v : {&wrist_mean_, &wrist_std_, &finger_mean_, &finger_std_})
      expand(*v, a.n_motion_frames);
    macs_ = goal0_.multiply_adds() + goal1_.multiply_adds() + decoder_.multiply_adds();
    if (a.baseline()) {
      macs_ += tip0_.multiply_adds() + tip1_.multiply_adds() + wrist_fc_.multiply_adds() +
               finger_fc_.multiply_adds();
      macs_ += a.cell == Architecture::Cell::gru
                   ? wrist_gru_.multiply_adds() + finger_gru_.multiply_adds()
                   : wrist_lstm_.multiply_adds() + finger_lstm_.multiply_adds();
    }
    for (const nn::ResidualDenseBlock& r : rdb_) macs_ += r.multiply_adds();
    weight_bytes_ = goal0_.bytes() + goal1_.bytes() + decoder_.bytes() + tip0_.bytes() +
                    tip1_.bytes() + wrist_fc_.bytes() + finger_fc_.bytes() + wrist_gru_.bytes() +
                    finger_gru_.bytes() + wrist_lstm_.bytes() + finger_lstm_.bytes();
    for (const nn::ResidualDenseBlock& r : rdb_) weight_bytes_ += r.bytes();
    return {};
  }

  // PyTorch's flatten of the RNN output [B, N, H] -> [B, N H] from rows padded to Hp.
  static void flatten(const float* seq, int batch, int frames, int hidden, float* dst) noexcept {
    const int hp = nn::simd::padded(hidden);
    for (int r = 0; r < batch * frames; ++r)
      std::memcpy(dst + static_cast<std::size_t>(r) * hidden,
                  seq + static_cast<std::size_t>(r) * hp, sizeof(float) * hidden);
  }

  Architecture arch_;
  Options options_;
  std::vector<float> goal_mean_, goal_std_, tip_mean_, tip_std_, wrist_mean_, wrist_std_,
      finger_mean_, finger_std_, out_mean_, out_std_, lower_, upper_;
  nn::Dense goal0_, goal1_, tip0_, tip1_, wrist_fc_, finger_fc_, decoder_;
  nn::Gru wrist_gru_, finger_gru_;
  nn::Lstm wrist_lstm_, finger_lstm_;
  std::vector<nn::ResidualDenseBlock> rdb_;
  nn::Layout f_;
  int seg_[4] = {0, 0, 0, 0};
  int hidden_rows_ = 0, block_rows_ = 0;
  std::size_t macs_ = 0, weight_bytes_ = 0;
};

inline Workspace::Workspace(const Model& model, int capacity)
    : model_(&model), capacity_(capacity < 1 ? 1 : capacity),
      buf_(model.plan(capacity < 1 ? 1 : capacity).end),
      nz_(static_cast<std::size_t>(
          std::max(model.architecture().goal_inputs(), model.block_rows_))) {}

} // namespace frethand
