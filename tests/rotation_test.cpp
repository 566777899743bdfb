// Euler <-> quaternion <-> matrix against scipy (tests/fixtures/make_rotation_fixture.py), and
// the portable sin / cos / atan2 they are built on against the C library's.
#include <frethand/core/rotation.hpp>

#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace frethand;

namespace {

struct Row {
  std::string kind;
  std::vector<double> v;
};

std::vector<Row> load_fixture() {
  std::ifstream in(std::string(FRETHAND_FIXTURE_DIR) + "/rotation_scipy.csv");
  REQUIRE_MESSAGE(in.good(), "missing tests/fixtures/rotation_scipy.csv");
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    Row r;
    std::getline(ss, r.kind, ',');
    std::string cell;
    while (std::getline(ss, cell, ',')) r.v.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

double max_matrix_diff(const Mat3& a, const Mat3& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * kPi)); }

} // namespace

TEST_CASE("Euler -> quaternion and matrix match scipy XYZ within 1e-6") {
  const auto rows = load_fixture();
  int cases = 0;
  double worst = 0;
  for (const Row& r : rows) {
    if (r.kind != "e2q") continue;
    const Vec3 e(r.v[0], r.v[1], r.v[2]);
    const Quat q = euler_to_quat(e);
    const Quat ref(r.v[6], r.v[3], r.v[4], r.v[5]); // scipy is scalar-last
    const double sign = glm::dot(q, ref) < 0 ? -1.0 : 1.0;
    double d = 0;
    for (int i = 0; i < 4; ++i) d = std::max(d, std::abs(sign * q[i] - ref[i]));
    Mat3 mref;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) mref[col][row] = r.v[7 + row * 3 + col];
    d = std::max(d, max_matrix_diff(euler_to_matrix(e), mref));
    d = std::max(d, max_matrix_diff(quat_to_matrix(q), mref));
    worst = std::max(worst, d);
    ++cases;
  }
  MESSAGE("euler->quat/matrix cases: " << cases << ", max error " << worst);
  CHECK(cases >= 1000);
  CHECK(worst < 1e-6);
}

TEST_CASE("quaternion -> Euler matches scipy XYZ within 1e-6, also at gimbal lock") {
  const auto rows = load_fixture();
  int cases = 0, gimbal = 0;
  double worst = 0;
  for (const Row& r : rows) {
    if (r.kind != "q2e") continue;
    const Quat q(r.v[3], r.v[0], r.v[1], r.v[2]);
    const Vec3 e = quat_to_euler(q);
    const Vec3 ref(r.v[4], r.v[5], r.v[6]);
    // Both sides must describe the same rotation ...
    const double rot_err = max_matrix_diff(euler_to_matrix(e), euler_to_matrix(ref));
    worst = std::max(worst, rot_err);
    // ... and away from the lock the same angles (at the lock only a +- c is defined, and near
    // it the split is ill-conditioned for any implementation).
    if (std::abs(std::abs(ref.y) - kPi / 2) > 1e-4) {
      for (int i = 0; i < 3; ++i) worst = std::max(worst, angle_diff(e[i], ref[i]));
    } else {
      ++gimbal;
      if (std::abs(e.z) < 1e-12) worst = std::max(worst, angle_diff(e.y, ref.y));
    }
    ++cases;
  }
  MESSAGE("quat->euler cases: " << cases << " (" << gimbal << " at/near gimbal lock), max error "
                                << worst);
  CHECK(cases >= 1000);
  CHECK(gimbal >= 20);
  CHECK(worst < 1e-6);
}

TEST_CASE("exact gimbal lock folds the rotation into the first angle like scipy") {
  const Vec3 e = quat_to_euler(euler_to_quat(Vec3(0.3, kPi / 2, 0.2)));
  CHECK(e.x == doctest::Approx(0.5).epsilon(1e-9));
  CHECK(e.y == doctest::Approx(kPi / 2).epsilon(1e-9));
  CHECK(e.z == doctest::Approx(0.0));
  const Vec3 n = quat_to_euler(euler_to_quat(Vec3(0.3, -kPi / 2, 0.2)));
  CHECK(n.x == doctest::Approx(0.1).epsilon(1e-9));
  CHECK(n.z == doctest::Approx(0.0));
}

namespace {
// |a - b| in units in the last place of b.
double ulps(double a, double b) {
  if (a == b) return 0.0;
  const double unit = b == 0.0 ? DBL_TRUE_MIN : std::nextafter(std::abs(b), INFINITY) - std::abs(b);
  return std::abs(a - b) / unit;
}
} // namespace

TEST_CASE("portable sin, cos and atan2 stay within a few ulps of the C library's") {
  // The C library is itself within about an ulp of the exact value, so this bounds the portable
  // functions' error; the measured worst cases are 1, 1 and 5 ulps.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-4 * kPi, 4 * kPi), coordinate(-2.0, 2.0);
  double sin_ulps = 0, cos_ulps = 0, atan2_ulps = 0;
  int sincos_differs = 0; // sincos must give the bits of sin and cos apart
  for (int i = 0; i < 200000; ++i) {
    const double x = angle(rng), y = coordinate(rng), z = coordinate(rng);
    sin_ulps = std::max(sin_ulps, ulps(portable::sin(x), std::sin(x)));
    cos_ulps = std::max(cos_ulps, ulps(portable::cos(x), std::cos(x)));
    const portable::SinCos both = portable::sincos(x);
    sincos_differs += both.sin != portable::sin(x) || both.cos != portable::cos(x);
    atan2_ulps = std::max(atan2_ulps, ulps(portable::atan2(y, z), std::atan2(y, z)));
  }
  MESSAGE("worst ulps: sin " << sin_ulps << ", cos " << cos_ulps << ", atan2 " << atan2_ulps);
  CHECK(sin_ulps <= 2);
  CHECK(cos_ulps <= 2);
  CHECK(atan2_ulps <= 8);
  CHECK(sincos_differs == 0);
  // The C library's results, signs included, on the axes (0, +-pi/2, +-pi), and the diagonals.
  for (const double y : {0.0, -0.0, 1.0, -1.0})
    for (const double x : {0.0, -0.0, 1.0, -1.0}) {
      INFO("atan2(" << y << ", " << x << ")");
      if (x == 0.0 || y == 0.0) {
        CHECK(portable::atan2(y, x) == std::atan2(y, x));
        CHECK(std::signbit(portable::atan2(y, x)) == std::signbit(std::atan2(y, x)));
      } else {
        CHECK(ulps(portable::atan2(y, x), std::atan2(y, x)) <= 2);
      }
    }
  CHECK(portable::sin(0.0) == 0.0);
  CHECK(portable::cos(0.0) == 1.0);
  CHECK(std::isnan(portable::sin(NAN)));
  CHECK(std::isnan(portable::atan2(NAN, 1.0)));
  CHECK(portable::sin(1e6) == std::sin(1e6)); // beyond kLibraryFallback: the C library's
}
