// Google Benchmark suite of the neural runtime. One run measures: the FMA peak of one core
// with the process's kernels (nn/kernels.hpp; FRETHAND_KERNELS forces a set), layers of the
// reference network (random weights of the shipped sizes) beside the same goal layer and block
// as plain Eigen mat-vecs, one frame of the shipped models (weights_tool/models) at batch 1, 8,
// 64 and 256 (Baseline, also with fp16 weights, and Notes Only), and the same shipped network in
// libtorch with the same weights. Every network benchmark reports `macs` (multiply-adds per hand
// per frame), `gflops` (achieved, 2 flops per MAC) and `peak_pct` (its share of peak/fma); the
// summary at the end prints the ratios. --benchmark_format=json writes JSON on stdout (the
// summary then goes to stderr). Stable names (tracked across commits):
//   frame/baseline/batch:1   frame/baseline/batch:256   libtorch/baseline/batch:1   peak/fma
#include "frethand/core/hand.hpp"
#include "frethand/nn/model.hpp"

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#ifdef FRETHAND_HAVE_TORCH
#include <ATen/Parallel.h>
#include <torch/script.h>
#endif

namespace {

using frethand::Inputs;
using frethand::Model;
using frethand::Workspace;
namespace nn = frethand::nn;

std::string reference_path(bool baseline) {
  return std::string(FRETHAND_BENCH_MODELS) + "/reference_" +
         (baseline ? "baseline.fhm" : "notes_only.fhm");
}
std::string shipped_path(bool baseline) {
  return std::string(FRETHAND_SHIPPED_MODELS) + "/" +
         (baseline ? "baseline.fhm" : "notes_only.fhm");
}

const Model& load(const std::string& path, frethand::ModelOptions options = {}) {
  static std::map<std::tuple<std::string, bool, nn::WeightStorage>, Model> cache;
  const auto key = std::make_tuple(path, options.fast_activations, options.weights);
  auto it = cache.find(key);
  if (it == cache.end()) {
    auto m = Model::load(path, options);
    if (!m) {
      std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(), m.error().message.c_str());
      std::exit(1);
    }
    it = cache.emplace(key, std::move(m).value()).first;
  }
  return it->second;
}
const Model& reference(bool baseline) { return load(reference_path(baseline)); }
const Model& shipped(bool baseline, frethand::ModelOptions options = {}) {
  return load(shipped_path(baseline), options);
}

// Inputs like the real ones: one fretted note per goal frame in the model's goal encoding
// (goals.hpp; 2 of 12 or 4 of 13 features non-zero, and the goal layer skips the zeros), a pose
// history near the rest pose.
struct Frame {
  std::vector<float> goals, tips, wrist, fingers;
  Frame(const frethand::Architecture& a, int batch) {
    std::mt19937 rng(42);
    std::normal_distribution<float> n(0.f, 1.f);
    goals.assign(static_cast<std::size_t>(batch) * a.goal_inputs(), 0.f);
    const frethand::Fretboard board;
    std::array<float, frethand::kMaxGoalFeaturesPerFrame> one{};
    const auto width = std::min<std::size_t>(static_cast<std::size_t>(a.goal_features), one.size());
    for (int i = 0; i < batch * a.n_goal_frames; ++i) {
      frethand::FretSet g;
      frethand::GoalFingers who;
      const int string = 1 + static_cast<int>(rng() % 6), fret = 1 + static_cast<int>(rng() % 12),
                finger = 1 + static_cast<int>(rng() % 4);
      frethand::add_fingered_goal(g, who, string, fret, finger);
      who.position = std::max(1, fret - finger + 1);
      frethand::encode_goals(a.goal_encoding, g, who, board, one.data());
      std::copy_n(one.data(), width, goals.data() + static_cast<std::size_t>(i) * a.goal_features);
    }
    const frethand::Pose rest = frethand::rest_pose();
    const frethand::HandFrames posed =
        frethand::forward_kinematics(frethand::HandSkeleton::from_hand_length(), rest);
    for (int b = 0; b < batch; ++b)
      for (int f = 1; f <= frethand::kFingerCount; ++f)
        for (int i = 0; i < 3; ++i)
          tips.push_back(
              static_cast<float>(posed.position[frethand::fingertip_joint(f)][i] + 0.005 * n(rng)));
    const int frames = batch * std::max(a.n_motion_frames, 1);
    for (int k = 0; k < frames; ++k) {
      for (int i = 0; i < frethand::kWristDofs; ++i)
        wrist.push_back(static_cast<float>(rest[i] + 0.01 * n(rng)));
      for (int i = frethand::kWristDofs; i < frethand::kPoseSize; ++i)
        fingers.push_back(static_cast<float>(rest[i] + 0.05 * n(rng)));
    }
  }
  Inputs inputs(int batch) const {
    return Inputs{goals.data(), tips.data(), wrist.data(), fingers.data(), batch};
  }
};

void set_counters(benchmark::State& state, std::size_t macs, int batch) {
  state.counters["macs"] = static_cast<double>(macs);
  state.counters["gflops"] = benchmark::Counter(2.0 * static_cast<double>(macs) * batch * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
}

// One iteration = one frame for `batch` hands.
void frame(benchmark::State& state, bool baseline, frethand::ModelOptions options) {
  const int batch = static_cast<int>(state.range(0));
  const Model& m = shipped(baseline, options);
  const Frame f(m.architecture(), batch);
  Workspace ws(m, batch);
  std::vector<float> out(static_cast<std::size_t>(batch) * m.output_size());
  if (!m.forward(f.inputs(batch), ws, out.data())) {
    state.SkipWithError("the forward pass failed");
    return;
  }
  for (auto _ : state) {
    static_cast<void>(m.forward(f.inputs(batch), ws, out.data())); // checked once above
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, m.multiply_adds(), batch);
  state.counters["weight_kb"] = static_cast<double>(m.weight_bytes()) / 1024.0;
}

// Layers of the reference Baseline, built from its file like Model builds them.
struct Layers {
  nn::ModelFile file;
  nn::Dense goal0;
  nn::Gru finger, wrist;
  nn::ResidualDenseBlock rdb;
  std::vector<std::vector<float>> keep;
  // The goal layer and the first block again as plain Eigen matrices (column-major, Eigen's own
  // default), for the eigen/* comparison rows.
  Eigen::MatrixXf goal_w, fuse_w;
  Eigen::VectorXf goal_b, fuse_b;
  std::vector<Eigen::MatrixXf> inner_w;
  std::vector<Eigen::VectorXf> inner_b;

  static Eigen::MatrixXf matrix(const nn::Tensor& t) {
    const std::vector<float> v = t.to_vector();
    return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        v.data(), t.shape[0], t.shape[1]);
  }
  static Eigen::VectorXf vector(const nn::Tensor& t) {
    const std::vector<float> v = t.to_vector();
    return Eigen::Map<const Eigen::VectorXf>(v.data(), static_cast<Eigen::Index>(v.size()));
  }

  const float* t(const std::string& name) {
    keep.push_back(file.find(name)->to_vector());
    return keep.back().data();
  }
  nn::Gru stack(const std::string& p, int features, int hidden) {
    std::vector<nn::RecurrentLayerWeights> w;
    for (int l = 0; l < 3; ++l) {
      const std::string k = std::to_string(l);
      w.push_back({t(p + "weight_ih_l" + k), t(p + "weight_hh_l" + k), t(p + "bias_ih_l" + k),
                   t(p + "bias_hh_l" + k)});
    }
    return nn::Gru(features, hidden, 30, w);
  }
  Layers() : file(std::move(nn::ModelFile::read(reference_path(true))).value()) {
    const frethand::Architecture& a = reference(true).architecture();
    goal0 = nn::Dense(t("goal.0.weight"), t("goal.0.bias"), a.goal_width1,
                      nn::Layout::dense(a.goal_inputs(), false));
    finger = stack("finger.rnn.", a.finger_features, a.finger_hidden);
    wrist = stack("wrist.rnn.", a.wrist_features, a.wrist_hidden);
    std::vector<const float*> w, b;
    for (int c = 0; c < a.rdb_layers; ++c) {
      w.push_back(t("rdb.0.layers." + std::to_string(c) + ".weight"));
      b.push_back(t("rdb.0.layers." + std::to_string(c) + ".bias"));
    }
    rdb = nn::ResidualDenseBlock(nn::Layout::dense(a.concat_width()), a.rdb_growth, w, b,
                                 t("rdb.0.fuse.weight"), t("rdb.0.fuse.bias"));
    goal_w = matrix(*file.find("goal.0.weight"));
    goal_b = vector(*file.find("goal.0.bias"));
    for (int c = 0; c < a.rdb_layers; ++c) {
      inner_w.push_back(matrix(*file.find("rdb.0.layers." + std::to_string(c) + ".weight")));
      inner_b.push_back(vector(*file.find("rdb.0.layers." + std::to_string(c) + ".bias")));
    }
    fuse_w = matrix(*file.find("rdb.0.fuse.weight"));
    fuse_b = vector(*file.find("rdb.0.fuse.bias"));
  }
  static Layers& get() {
    static Layers l;
    return l;
  }
};

void layer_goal_dense(benchmark::State& state) {
  Layers& l = Layers::get();
  const Frame f(reference(true).architecture(), 1);
  nn::AlignedFloats y(static_cast<std::size_t>(l.goal0.out_rows()));
  const nn::Activation relu = nn::Activation::relu;
  for (auto _ : state) {
    l.goal0.forward(f.goals.data(), l.goal0.in_rows(), 1, y.data(), l.goal0.out_rows(), &relu,
                    false);
    benchmark::DoNotOptimize(y.data());
  }
  set_counters(state, l.goal0.multiply_adds(), 1);
}

void layer_rnn(benchmark::State& state, bool finger) {
  Layers& l = Layers::get();
  const nn::Gru& g = finger ? l.finger : l.wrist;
  const Frame f(reference(true).architecture(), 1);
  nn::AlignedFloats ws(g.workspace_floats(1));
  const float* x = finger ? f.fingers.data() : f.wrist.data();
  for (auto _ : state) benchmark::DoNotOptimize(g.forward(x, 1, ws.data(), false));
  set_counters(state, g.multiply_adds(), 1);
}

void eigen_goal_dense(benchmark::State& state) {
  Layers& l = Layers::get();
  const Frame f(reference(true).architecture(), 1);
  const Eigen::Map<const Eigen::VectorXf> x(f.goals.data(), l.goal_w.cols());
  Eigen::VectorXf y(l.goal_w.rows());
  for (auto _ : state) {
    y.noalias() = l.goal_w * x;
    y = (y + l.goal_b).cwiseMax(0.f);
    benchmark::DoNotOptimize(y.data());
  }
  set_counters(state, l.goal0.multiply_adds(), 1);
}

// The block's input: every feature 0.1, none zero (so the sparse batch-1 path skips nothing),
// restored each iteration because the block works in place.
constexpr float kRdbInput = 0.1f;

void layer_rdb(benchmark::State& state) {
  Layers& l = Layers::get();
  nn::AlignedFloats buf(static_cast<std::size_t>(l.rdb.rows()));
  nn::AlignedFloats scratch(static_cast<std::size_t>(l.rdb.features().rows));
  std::vector<int> nz(static_cast<std::size_t>(l.rdb.rows()));
  const int g0 = l.rdb.features().size();
  for (auto _ : state) {
    std::fill(buf.data(), buf.data() + g0, kRdbInput);
    l.rdb.forward(buf.data(), l.rdb.rows(), 1, nn::Activation::relu, false, scratch.data(),
                  nz.data());
    benchmark::DoNotOptimize(buf.data());
  }
  set_counters(state, l.rdb.multiply_adds(), 1);
}

void eigen_rdb(benchmark::State& state) {
  Layers& l = Layers::get();
  const Eigen::Index g0 = l.fuse_w.rows(), g = l.inner_w.front().rows();
  Eigen::VectorXf buf(l.fuse_w.cols()), fused(g0);
  for (auto _ : state) {
    buf.head(g0).setConstant(kRdbInput);
    for (std::size_t c = 0; c < l.inner_w.size(); ++c) {
      const Eigen::Index in = g0 + static_cast<Eigen::Index>(c) * g;
      auto h = buf.segment(in, g);
      h.noalias() = l.inner_w[c] * buf.head(in);
      h = (h + l.inner_b[c]).cwiseMax(0.f);
    }
    fused.noalias() = l.fuse_w * buf;
    buf.head(g0) += fused + l.fuse_b;
    benchmark::DoNotOptimize(buf.data());
  }
  set_counters(state, l.rdb.multiply_adds(), 1);
}

// Independent FMA chains on full registers of the process's kernels: one core's fp32 FMA peak.
void peak_fma(benchmark::State& state) {
  constexpr int reps = 256;
  double flops = 0;
  float sink = 0;
  for (auto _ : state) {
    flops = nn::kernels().fma_peak_loop(reps, &sink);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["gflops"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

#ifdef FRETHAND_HAVE_TORCH
struct Torch {
  torch::jit::Module module;
  explicit Torch(bool baseline)
      : module(torch::jit::load(std::string(FRETHAND_BENCH_MODELS) + "/shipped_" +
                                (baseline ? "baseline.pt" : "notes_only.pt"))) {
    module.eval();
  }
};

std::vector<torch::jit::IValue> torch_inputs(const Frame& f, const frethand::Architecture& a,
                                             int batch) {
  auto t = [](const std::vector<float>& v, std::vector<std::int64_t> shape) {
    return torch::from_blob(const_cast<float*>(v.data()), shape).clone();
  };
  std::vector<torch::jit::IValue> in{t(f.goals, {batch, a.n_goal_frames, a.goal_features})};
  if (a.baseline()) {
    in.emplace_back(t(f.tips, {batch, a.tip_features}));
    in.emplace_back(t(f.wrist, {batch, a.n_motion_frames, a.wrist_features}));
    in.emplace_back(t(f.fingers, {batch, a.n_motion_frames, a.finger_features}));
  }
  return in;
}

// The largest |frethand - libtorch| over one batch, printed in the summary.
double torch_max_diff = -1.0;

void libtorch(benchmark::State& state, bool baseline) {
  at::set_num_threads(1);
  const int batch = static_cast<int>(state.range(0));
  const Model& m = shipped(baseline);
  const Frame f(m.architecture(), batch);
  Torch net(baseline);
  const std::vector<torch::jit::IValue> in = torch_inputs(f, m.architecture(), batch);
  c10::InferenceMode guard;
  {
    Workspace ws(m, batch);
    std::vector<float> ours(static_cast<std::size_t>(batch) * m.output_size());
    if (!m.forward(f.inputs(batch), ws, ours.data())) {
      state.SkipWithError("the forward pass failed");
      return;
    }
    const at::Tensor theirs = net.module.forward(in).toTensor().contiguous();
    for (std::size_t i = 0; i < ours.size(); ++i)
      torch_max_diff = std::max(
          torch_max_diff, std::abs(static_cast<double>(ours[i] - theirs.data_ptr<float>()[i])));
  }
  for (auto _ : state) benchmark::DoNotOptimize(net.module.forward(in));
  set_counters(state, m.multiply_adds(), batch);
}
#endif

// Between the runs and the reporter that --benchmark_format names (console, json, csv): adds
// `peak_pct` (achieved GFLOP/s as a percentage of peak/fma's, the first benchmark) to every run
// with a `gflops` counter, and records the runs for the summary after the table. The summary goes
// to stdout beside the console table, to stderr beside json or csv (stdout stays one document).
class Summary : public benchmark::BenchmarkReporter {
public:
  explicit Summary(std::unique_ptr<benchmark::BenchmarkReporter> out, bool console)
      : out_(std::move(out)), console_(console) {}
  bool ReportContext(const Context& context) override {
    out_->SetOutputStream(&GetOutputStream());
    out_->SetErrorStream(&GetErrorStream());
    return out_->ReportContext(context);
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> shown = runs;
    for (const Run& r : runs) remember(r);
    const double peak = counter("peak/fma", "gflops");
    for (Run& r : shown) {
      auto g = r.counters.find("gflops");
      if (peak > 0 && g != r.counters.end() && r.run_name.str() != "peak/fma")
        r.counters["peak_pct"] = benchmark::Counter(100.0 * g->second.value / peak);
    }
    out_->ReportRuns(shown);
  }
  void Finalize() override {
    out_->Finalize();
    std::FILE* to = console_ ? stdout : stderr;
    std::fflush(stdout);
    const double peak = counter("peak/fma", "gflops");
    std::fprintf(to, "\nsummary (%s CPU times, as the counters; wall-clock in brackets)\n",
                 entries_.count("frame/baseline/batch:1") &&
                         entries_["frame/baseline/batch:1"].median
                     ? "median"
                     : "mean");
    if (peak > 0)
      std::fprintf(to, "  kernels %s; FMA peak of one core %.1f GFLOP/s\n",
                   nn::isa_name(nn::kernels().isa), peak);
    else
      std::fprintf(to, "  kernels %s; FMA peak not measured (peak/fma filtered out)\n",
                   nn::isa_name(nn::kernels().isa));
    for (const auto& [name, e] : entries_) {
      if (name == "peak/fma" || name.rfind("libtorch/", 0) == 0) continue;
      const double g = counter(name, "gflops");
      // Hands per iteration: frame/... cases name their batch, pool/... cases their hands.
      std::size_t at = name.find("batch:");
      if (at == std::string::npos) at = name.find("hands:");
      const double hands = at == std::string::npos ? 1 : std::stod(name.substr(at + 6));
      std::fprintf(to, "  %-34s %9.2f us [%9.2f] %8.3f us/hand", name.c_str(), e.ns * 1e-3,
                   e.real_ns * 1e-3, e.ns * 1e-3 / hands);
      if (g > 0 && peak > 0)
        std::fprintf(to, " %6.1f GFLOP/s = %5.1f %% of peak", g, 100 * g / peak);
      else if (g > 0)
        std::fprintf(to, " %6.1f GFLOP/s", g);
      std::fprintf(to, "\n");
    }
    const double macs = counter("frame/baseline/batch:1", "macs");
    if (macs > 0 && peak > 0)
      std::fprintf(to, "  Baseline: %.0f multiply-adds per frame; compute floor at peak %.2f us\n",
                   macs, 2 * macs / peak * 1e-3);
    for (const char* pair : {"goal_fc_360x128/batch:1", "rdb/batch:1"}) {
      const double ours = ns(std::string("layer/") + pair),
                   eigen = ns(std::string("eigen/") + pair);
      if (ours > 0 && eigen > 0)
        std::fprintf(to, "  Eigen / frethand, %-24s %6.2f x\n", pair, eigen / ours);
    }
    for (const char* b : {"1", "64"}) {
      const double t = ns(std::string("libtorch/baseline/batch:") + b);
      const double o = ns(std::string("frame/baseline/batch:") + b);
      if (t > 0 && o > 0)
        std::fprintf(to, "  libtorch / frethand at batch %-3s %8.1f x  (libtorch %.1f us [%.1f])\n",
                     b, t / o, t * 1e-3, real(std::string("libtorch/baseline/batch:") + b) * 1e-3);
    }
#ifdef FRETHAND_HAVE_TORCH
    if (torch_max_diff >= 0)
      std::fprintf(to, "  max |frethand - libtorch| on the benchmark inputs: %.2e\n",
                   torch_max_diff);
#endif
  }

private:
  struct Entry {
    double ns = -1, real_ns = -1; // CPU time (what the counters use) and wall-clock time
    bool median = false;
    std::map<std::string, double> counters;
  };
  // With repetitions the median aggregate, otherwise the last run.
  void remember(const Run& r) {
    if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") return;
    Entry& e = entries_[r.run_name.str()];
    if (r.run_type == Run::RT_Aggregate)
      e.median = true;
    else if (e.median)
      return;
    e.ns = r.GetAdjustedCPUTime();
    e.real_ns = r.GetAdjustedRealTime();
    for (const auto& [k, c] : r.counters) e.counters[k] = c.value;
  }
  double ns(const std::string& n) const {
    auto it = entries_.find(n);
    return it == entries_.end() ? -1.0 : it->second.ns;
  }
  double real(const std::string& n) const {
    auto it = entries_.find(n);
    return it == entries_.end() ? -1.0 : it->second.real_ns;
  }
  double counter(const std::string& n, const std::string& c) const {
    auto it = entries_.find(n);
    if (it == entries_.end()) return -1.0;
    auto v = it->second.counters.find(c);
    return v == it->second.counters.end() ? -1.0 : v->second;
  }

  std::unique_ptr<benchmark::BenchmarkReporter> out_;
  bool console_;
  std::map<std::string, Entry> entries_;
};

// The reporter of --benchmark_format, console (default) or json (Google Benchmark ignores the
// flag once a reporter is passed to it); null for another format, after saying so.
std::unique_ptr<benchmark::BenchmarkReporter> format_reporter(int argc, char** argv,
                                                              bool& console) {
  std::string format = "console";
  const std::string flag = "--benchmark_format=";
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind(flag, 0) == 0) format = std::string(argv[i]).substr(flag.size());
  console = format == "console";
  if (console) return std::make_unique<benchmark::ConsoleReporter>();
  if (format == "json") return std::make_unique<benchmark::JSONReporter>();
  std::fprintf(stderr, "frethand_bench: --benchmark_format=%s: console or json\n", format.c_str());
  return nullptr;
}

} // namespace

int main(int argc, char** argv) {
  using frethand::ModelOptions;
  const ModelOptions exact{}, fast{true}, half{false, nn::WeightStorage::f16};
  benchmark::RegisterBenchmark("peak/fma", peak_fma);
  for (int b : {1, 8, 64, 256})
    benchmark::RegisterBenchmark("frame/baseline", frame, true, exact)->ArgName("batch")->Arg(b);
  benchmark::RegisterBenchmark("frame/baseline_fast", frame, true, fast)->ArgName("batch")->Arg(1);
  for (int b : {1, 256})
    benchmark::RegisterBenchmark("frame/baseline_f16", frame, true, half)->ArgName("batch")->Arg(b);
  for (int b : {1, 64})
    benchmark::RegisterBenchmark("frame/notes_only", frame, false, exact)->ArgName("batch")->Arg(b);
  benchmark::RegisterBenchmark("layer/goal_fc_360x128/batch:1", layer_goal_dense);
  benchmark::RegisterBenchmark("eigen/goal_fc_360x128/batch:1", eigen_goal_dense);
  benchmark::RegisterBenchmark("layer/finger_gru_3x25x30/batch:1", layer_rnn, true);
  benchmark::RegisterBenchmark("layer/wrist_gru_3x6x30/batch:1", layer_rnn, false);
  benchmark::RegisterBenchmark("layer/rdb/batch:1", layer_rdb);
  benchmark::RegisterBenchmark("eigen/rdb/batch:1", eigen_rdb);
#ifdef FRETHAND_HAVE_TORCH
  for (int b : {1, 64})
    benchmark::RegisterBenchmark("libtorch/baseline", libtorch, true)->ArgName("batch")->Arg(b);
#endif
  bool console = true;
  std::unique_ptr<benchmark::BenchmarkReporter> out = format_reporter(argc, argv, console);
  if (!out) return 2;
  Summary summary(std::move(out), console);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks(&summary);
  benchmark::Shutdown();
  return 0;
}
