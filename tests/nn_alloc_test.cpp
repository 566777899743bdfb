// Real-time discipline: forward() must not allocate. Every global operator new of this test
// executable is replaced by a counting one; thousands of frames must count zero.
#include "frethand/model.hpp"
#include "nn_fixture.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// The replaced operator new below allocates with malloc, so free is the matching release; GCC
// cannot see that across the replacement and warns.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* counted(std::size_t n, std::size_t align = 0) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = align ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n);
  return p;
}
} // namespace

void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

TEST_CASE("forward allocates nothing over thousands of frames") {
  // The counter itself works: a vector allocates.
  counting = true;
  { std::vector<int> v(3); }
  counting = false;
  REQUIRE(allocations.load() >= 1);

  for (const char* name : {"gru", "lstm", "notes_only"})
    for (bool fast : {false, true}) {
      const std::string n = name;
      CAPTURE(n);
      CAPTURE(fast);
      auto m = frethand::Model::load(nn_test::fixture("network_" + n + ".fhm"),
                                     frethand::ModelOptions{fast});
      REQUIRE(m.ok());
      const frethand::nn::ModelFile io = nn_test::open("network_" + n + "_io.fhm");
      const std::vector<float> goals = nn_test::tensor(io, "goals");
      std::vector<float> tips, wrist, fingers;
      if (io.find("tips")) {
        tips = nn_test::tensor(io, "tips");
        wrist = nn_test::tensor(io, "wrist");
        fingers = nn_test::tensor(io, "fingers");
      }
      frethand::Workspace ws(m.value(), 4);
      std::vector<float> out(4 * 31);
      frethand::Inputs in{goals.data(), tips.data(), wrist.data(), fingers.data(), 1};
      allocations = 0;
      counting = true;
      bool ok = true;
      for (int frame = 0; frame < 3000; ++frame) {
        in.batch = 1 + frame % 4;
        ok = m.value().forward(in, ws, out.data()) && ok;
      }
      counting = false;
      CHECK(ok);
      CHECK(allocations.load() == 0);
    }
}
