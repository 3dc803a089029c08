// Neighbour search against an O(N^2) brute force over minimum images, across the periodic
// boundaries and after re-sorting; contact history follows the particle ids.
#include <catch2/catch.hpp>
#include <algorithm>
#include <random>

#include "dem/cell_grid.hpp"
#include "dem/neighbor.hpp"
#include "dem/particles.hpp"
#include "dem/shear_cell.hpp"

using namespace segflow::dem;

namespace {
// A history value that names its pair, oriented from a to b.
void tag(std::int32_t a, std::int32_t b, double* s) {
  const double sign = a < b ? 1.0 : -1.0;
  const double lo = std::min(a, b), hi = std::max(a, b);
  s[0] = sign * lo;
  s[1] = sign * hi;
  s[2] = sign * 0.5;
}
}  // namespace

TEST_CASE("neighbour list equals brute force, across periodic boundaries and after re-sorting", "[dem][neighbor]") {
  for (double R : {1.0, 2.0, 3.5}) {
    BedSpec b;
    b.size_ratio = R;
    b.length = 0.03;
    b.width = 0.02;
    b.depth = 0.012;
    b.seed = 11;
    Particles p;
    generate_bed(b, p);
    const Box box{b.length, b.width};
    NeighborList nl;
    nl.skin = 0.3 * b.d_l / R;
    build_neighbor_list(p, box, nl);
    const auto brute = brute_force_pairs(p, box, nl.skin);
    CHECK(listed_pairs(p, box, nl, nl.skin) == brute);
    // Some listed pairs wrap around x or y.
    std::size_t wrapped = 0;
    for (std::size_t a = 0; a < p.size(); ++a)
      for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
        const auto q = static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]);
        wrapped += std::fabs(p.x[a] - p.x[q]) > 0.5 * b.length || std::fabs(p.y[a] - p.y[q]) > 0.5 * b.width;
      }
    INFO("R = " << R << ", N = " << p.size() << ", pairs = " << brute.size() << ", wrapped = " << wrapped);
    CHECK(wrapped > 0);
    // Tag every history with its pair, move everything by less than skin/2, rebuild (re-sort).
    for (std::size_t a = 0; a < p.size(); ++a)
      for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e)
        tag(p.id[a], p.id[static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)])], &nl.xi[3 * static_cast<std::size_t>(e)]);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.49 * nl.skin / std::sqrt(3.0), 0.49 * nl.skin / std::sqrt(3.0));
    for (std::size_t k = 0; k < p.size(); ++k) {
      p.x[k] = std::fmod(p.x[k] + u(rng) + b.length, b.length);
      p.y[k] = std::fmod(p.y[k] + u(rng) + b.width, b.width);
      p.z[k] += u(rng);
    }
    // Every particle moved by less than skin/2, so the old list still holds every pair now in
    // contact (the skin argument).
    const auto touching = brute_force_pairs(p, box, 0.0);
    const auto old_touching = listed_pairs(p, box, nl, 0.0);
    CHECK(old_touching == touching);
    const std::vector<std::int32_t> ids_before = p.id;
    build_neighbor_list(p, box, nl);
    CHECK(p.id != ids_before);  // re-sorted
    CHECK(listed_pairs(p, box, nl, nl.skin) == brute_force_pairs(p, box, nl.skin));
    // Every carried history belongs to its pair with the right orientation; new pairs start at 0.
    std::size_t carried = 0, bad = 0;
    for (std::size_t a = 0; a < p.size(); ++a)
      for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
        const double* s = &nl.xi[3 * static_cast<std::size_t>(e)];
        if (s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0) continue;
        double want[3];
        tag(p.id[a], p.id[static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)])], want);
        bad += s[0] != want[0] || s[1] != want[1] || s[2] != want[2];
        ++carried;
      }
    CHECK(bad == 0);
    CHECK(carried > brute.size() / 2);
  }
}

TEST_CASE("a box two cells wide lists each periodic neighbour once (the stencil's cells deduplicated)",
          "[dem][neighbor]") {
  // Two cells across y: the stencil's y - 1 and y + 1 are one cell, which a walk over all 27
  // cells would visit twice, listing its pairs twice. Wider boxes skip that check.
  BedSpec b;
  b.length = 0.03;
  b.depth = 0.012;
  b.seed = 3;
  const double skin = 0.15 * b.d_l;
  b.width = 2.5 * (b.d_l * (1.0 + b.spread) + skin);  // 2.5 cut-offs at the largest diameter
  Particles p;
  generate_bed(b, p);
  const Box box{b.length, b.width};
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  REQUIRE(make_cell_grid(b.length, b.width, 0.0, b.depth, 2.0 * r_max + skin).ny == 2);
  NeighborList nl;
  nl.skin = skin;
  build_neighbor_list(p, box, nl);
  const auto brute = brute_force_pairs(p, box, nl.skin);
  REQUIRE(brute.size() > 100);
  CHECK(listed_pairs(p, box, nl, nl.skin) == brute);  // a pair listed twice would show here
}

TEST_CASE("a periodic box narrower than two cutoffs is refused", "[dem][neighbor]") {
  Particles p;
  p.add(0.001, 0.001, 0.01, 0.004, 1000.0, kLarge);
  NeighborList nl;
  nl.skin = 4e-4;
  CHECK_THROWS_AS(build_neighbor_list(p, Box{0.008, 0.02}, nl), std::invalid_argument);
}

TEST_CASE("in a sheared bed the list (affine-corrected rebuild criterion) never misses a contact", "[dem][neighbor]") {
  ShearCellSpec s;
  s.bed.length = s.bed.width = 5 * s.bed.d_l;
  s.bed.depth = 4 * s.bed.d_l;
  s.numerics.skin = 0.1 * s.bed.d_l;
  s.effects = Effects::from_names(effect_names());
  s.physics.shear_rate = 50.0;  // five times the default: a hard case for the criterion
  System sys = make_system(s);
  sys.run(static_cast<std::int64_t>(0.15 / sys.dt()));  // settle
  sys.set_shearing(true);
  const std::int64_t builds0 = sys.counters().neighbor_builds;
  std::size_t touching_compared = 0, mismatches = 0;
  // Beside the production criterion, the plain rule on the same trajectory: a list expires when
  // some particle has moved skin/2 from where the build saw it (x0, y0, z0), shear included.
  // For each interval between two production builds: its length, and the step at which the plain
  // rule would already have expired.
  const Box box = sys.box();
  auto raw_displacement = [&box](const Particles& p) {
    double d2 = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      double dx = p.x[k] - p.x0[k], dy = p.y[k] - p.y0[k];
      dx -= box.length * std::round(dx / box.length);
      dy -= box.width * std::round(dy / box.width);
      const double dz = p.z[k] - p.z0[k];
      d2 = std::max(d2, dx * dx + dy * dy + dz * dz);
    }
    return std::sqrt(d2);
  };
  std::int64_t builds = sys.counters().neighbor_builds, since = 0, plain_at = -1;
  std::vector<std::int64_t> intervals, plain_expiry;
  for (int k = 0; k < 6000; ++k) {
    sys.step();
    ++since;
    if (sys.counters().neighbor_builds != builds) {  // a production rebuild in this step
      intervals.push_back(since);
      plain_expiry.push_back(plain_at);
      builds = sys.counters().neighbor_builds;
      since = 0;
      plain_at = -1;
    } else if (plain_at < 0 && raw_displacement(sys.particles()) > 0.5 * sys.neighbors().skin) {
      plain_at = since;
    }
    if (k % 50 == 0) {
      const auto touching = brute_force_pairs(sys.particles(), sys.box(), 0.0);
      touching_compared += touching.size();
      mismatches += listed_pairs(sys.particles(), sys.box(), sys.neighbors(), 0.0) != touching;
    }
  }
  INFO(sys.counters().neighbor_builds - builds0 << " rebuilds in 6000 steps");
  CHECK(mismatches == 0);
  // the comparison means something only if the bed was dense: at least ~1 contact per particle per check
  CHECK(touching_compared > 120 * sys.particles().size() / 2);
  // The plain rule expires inside almost every interval the production criterion lets run, and
  // earlier: the production list lives longer than the plain skin/2 one would on this
  // trajectory (measured: 58 against 30 steps at five times the default shear rate, where the
  // shear's own term s cut shortens the production limit fastest).
  REQUIRE(intervals.size() > 3);
  std::size_t expired = 0;
  double life = 0.0, plain_life = 0.0;
  for (std::size_t i = 1; i < intervals.size(); ++i) {
    if (plain_expiry[i] < 0) continue;
    ++expired;
    life += static_cast<double>(intervals[i]);
    plain_life += static_cast<double>(plain_expiry[i]);
  }
  const double n_expired = static_cast<double>(expired);
  INFO(intervals.size() << " intervals; the plain rule expired in " << expired << ", after " << plain_life / n_expired
                        << " steps on average against the production list's " << life / n_expired);
  CHECK(n_expired >= 0.9 * static_cast<double>(intervals.size() - 1));
  CHECK(life > 1.5 * plain_life);
}
