// Parity of each layer type with PyTorch (fixtures from weights_tool/fixtures.py), and the
// documented error bounds of the fast activations.
#include "frethand/nn/gru.hpp"
#include "frethand/nn/lstm.hpp"
#include "frethand/nn/rdb.hpp"
#include "nn_fixture.hpp"

using namespace frethand::nn;
using nn_test::max_abs_diff;
using nn_test::tensor;

namespace {

std::vector<float> activate(const std::vector<float>& x, Activation a, bool fast) {
  AlignedFloats buf(static_cast<std::size_t>(simd::padded(static_cast<int>(x.size()))));
  std::copy(x.begin(), x.end(), buf.data());
  apply(a, fast, buf.data(), buf.size());
  return std::vector<float>(buf.data(), buf.data() + x.size());
}

// Copies [batch, n] row-major into a padded column-per-hand buffer.
AlignedFloats columns(const std::vector<float>& x, int batch, int n, int ld) {
  AlignedFloats buf(static_cast<std::size_t>(ld) * batch);
  for (int b = 0; b < batch; ++b)
    std::copy(x.begin() + b * n, x.begin() + (b + 1) * n, buf.data() + b * ld);
  return buf;
}

std::vector<float> rows(const float* buf, int batch, int n, int ld) {
  std::vector<float> out;
  for (int b = 0; b < batch; ++b) out.insert(out.end(), buf + b * ld, buf + b * ld + n);
  return out;
}

template <class Stack> void check_recurrent(const char* file) {
  const ModelFile f = nn_test::open(file);
  const Tensor* x = f.find("x");
  REQUIRE(x);
  const int batch = static_cast<int>(x->shape[0]), steps = static_cast<int>(x->shape[1]),
            input = static_cast<int>(x->shape[2]);
  const Tensor* h_n = f.find("h_n");
  REQUIRE(h_n);
  const int layers = static_cast<int>(h_n->shape[0]), hidden = static_cast<int>(h_n->shape[2]);
  std::vector<std::vector<float>> keep;
  std::vector<RecurrentLayerWeights> w;
  for (int l = 0; l < layers; ++l)
    for (const char* n : {"weight_ih_l", "weight_hh_l", "bias_ih_l", "bias_hh_l"})
      keep.push_back(tensor(f, n + std::to_string(l)));
  for (int l = 0; l < layers; ++l)
    w.push_back({keep[4 * l].data(), keep[4 * l + 1].data(), keep[4 * l + 2].data(),
                 keep[4 * l + 3].data()});
  const Stack rnn(input, hidden, steps, w);
  AlignedFloats ws(rnn.workspace_floats(batch));
  const std::vector<float> xv = tensor(f, "x");
  // Batch 1 (the register-resident single-hand path) for every hand on its own.
  for (int b = 0; b < batch; ++b) {
    const float* seq = rnn.forward(xv.data() + b * steps * input, 1, ws.data(), false);
    const std::vector<float> y = tensor(f, "y");
    CHECK(max_abs_diff(rows(seq, steps, hidden, rnn.hidden_rows()),
                       std::vector<float>(y.begin() + b * steps * hidden,
                                          y.begin() + (b + 1) * steps * hidden)) < 1e-5f);
  }
  for (bool fast : {false, true}) {
    const float* seq = rnn.forward(xv.data(), batch, ws.data(), fast);
    const float tol = fast ? 2e-3f : 1e-5f; // fast: gate errors <= 1e-4 accumulate over steps
    CHECK(max_abs_diff(rows(seq, batch * steps, hidden, rnn.hidden_rows()), tensor(f, "y")) < tol);
    std::vector<float> hn, cn;
    for (int l = 0; l < layers; ++l)
      for (int b = 0; b < batch; ++b) {
        const float* h = rnn.last_hidden(ws.data(), batch, l, b);
        hn.insert(hn.end(), h, h + hidden);
        if (Stack::gates == 4) {
          const float* c = rnn.last_cell(ws.data(), batch, l, b);
          cn.insert(cn.end(), c, c + hidden);
        }
      }
    CHECK(max_abs_diff(hn, tensor(f, "h_n")) < tol);
    if (Stack::gates == 4) CHECK(max_abs_diff(cn, tensor(f, "c_n")) < tol);
  }
}

} // namespace

TEST_CASE("activations match PyTorch; fast approximations stay within their documented error") {
  const ModelFile f = nn_test::open("activations.fhm");
  const std::vector<float> x = tensor(f, "x");
  struct Case {
    Activation a;
    const char* name;
    float fast_bound;
  };
  for (const Case& c :
       {Case{Activation::relu, "relu", 0.f}, Case{Activation::elu, "elu", 2e-4f},
        Case{Activation::tanh, "tanh", 1e-4f}, Case{Activation::sigmoid, "sigmoid", 5e-5f}}) {
    const std::string name = c.name;
    CAPTURE(name);
    const std::vector<float> want = tensor(f, c.name);
    CHECK(max_abs_diff(activate(x, c.a, false), want) < 1e-6f);
    const float fast = max_abs_diff(activate(x, c.a, true), want);
    CHECK(fast <= c.fast_bound);
    MESSAGE(name << " fast max abs error " << fast);
  }
}

TEST_CASE("dense layer matches nn.Linear for a batch") {
  const ModelFile f = nn_test::open("dense.fhm");
  const Tensor* w = f.find("weight");
  REQUIRE(w);
  const int out = static_cast<int>(w->shape[0]), in = static_cast<int>(w->shape[1]);
  const std::vector<float> wv = tensor(f, "weight"), bv = tensor(f, "bias"), x = tensor(f, "x");
  const int batch = static_cast<int>(x.size()) / in;
  const Dense d(wv.data(), bv.data(), out, Layout::dense(in, false));
  for (int b : {1, batch}) { // batch 1 takes the mat-vec path, batch 5 the blocked product
    AlignedFloats y(static_cast<std::size_t>(d.out_rows()) * b);
    d.forward(x.data(), in, b, y.data(), d.out_rows(), nullptr, false);
    const std::vector<float> want = tensor(f, "y");
    CHECK(max_abs_diff(rows(y.data(), b, out, d.out_rows()),
                       std::vector<float>(want.begin(), want.begin() + b * out)) < 1e-5f);
  }
}

TEST_CASE("multi-layer GRU matches nn.GRU (r, z, n; reset-after; separate biases)") {
  for (const char* f : {"gru.fhm", "gru_h25.fhm", "gru_h40.fhm"}) {
    const std::string name = f;
    CAPTURE(name);
    check_recurrent<Gru>(f);
  }
}

TEST_CASE("multi-layer LSTM matches nn.LSTM (i, f, g, o)") { check_recurrent<Lstm>("lstm.fhm"); }

TEST_CASE("residual dense block matches weights_tool.network.ResidualDenseBlock") {
  const ModelFile f = nn_test::open("rdb.fhm");
  const Tensor* fuse = f.find("fuse.weight");
  const Tensor* first = f.find("layers.0.weight");
  REQUIRE(fuse);
  REQUIRE(first);
  const int g0 = static_cast<int>(fuse->shape[0]), growth = static_cast<int>(first->shape[0]);
  const int layers = (static_cast<int>(fuse->shape[1]) - g0) / growth;
  std::vector<std::vector<float>> keep;
  std::vector<const float*> w, b;
  for (int c = 0; c < layers; ++c) {
    keep.push_back(tensor(f, "layers." + std::to_string(c) + ".weight"));
    keep.push_back(tensor(f, "layers." + std::to_string(c) + ".bias"));
  }
  for (int c = 0; c < layers; ++c) {
    w.push_back(keep[2 * c].data());
    b.push_back(keep[2 * c + 1].data());
  }
  const std::vector<float> fw = tensor(f, "fuse.weight"), fb = tensor(f, "fuse.bias");
  const ResidualDenseBlock rdb(Layout::dense(g0), growth, w, b, fw.data(), fb.data());
  const std::vector<float> x = tensor(f, "x");
  const int batch = static_cast<int>(x.size()) / g0;
  AlignedFloats buf = columns(x, batch, g0, rdb.rows());
  AlignedFloats scratch(static_cast<std::size_t>(simd::padded(g0)) * batch);
  std::vector<int> nz(static_cast<std::size_t>(rdb.rows()));
  rdb.forward(buf.data(), rdb.rows(), batch, Activation::elu, false, scratch.data(), nz.data());
  CHECK(max_abs_diff(rows(buf.data(), batch, g0, rdb.rows()), tensor(f, "y")) < 1e-5f);
  // Batch 1 takes the sparse path (zero inputs skipped): each hand alone, same result.
  REQUIRE(batch > 1);
  const std::vector<float> y = tensor(f, "y");
  for (int j = 0; j < batch; ++j) {
    const std::vector<float> xj(x.begin() + j * g0, x.begin() + (j + 1) * g0),
        yj(y.begin() + j * g0, y.begin() + (j + 1) * g0);
    AlignedFloats one = columns(xj, 1, g0, rdb.rows());
    rdb.forward(one.data(), rdb.rows(), 1, Activation::elu, false, scratch.data(), nz.data());
    CHECK(max_abs_diff(rows(one.data(), 1, g0, rdb.rows()), yj) < 1e-5f);
  }
}
