#include "dem/neighbor.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/cell_grid.hpp"
#include "dem/integrator.hpp"
#include "dem/particle_steps.hpp"

namespace segflow::dem {

std::size_t NeighborList::bytes() const {
  return start.capacity() * sizeof(std::int32_t) + j.capacity() * sizeof(std::int32_t) +
         m_eff.capacity() * sizeof(double) + xi.capacity() * sizeof(double);
}

namespace {

// Old contacts with a non-zero spring, grouped by the lower id: partner id and the spring
// oriented from the lower id to the higher.
struct HistoryTable {
  std::vector<std::int32_t> start, partner;
  std::vector<double> xi;
};

HistoryTable collect_history(const Particles& p, const NeighborList& nl) {
  HistoryTable t;
  const std::size_t n = p.size();
  t.start.assign(n + 2, 0);
  if (nl.start.size() != n + 1) return t;  // first build
  auto each = [&](auto&& f) {
    for (std::size_t a = 0; a < n; ++a)
      for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
        const double* s = &nl.xi[3 * static_cast<std::size_t>(e)];
        if (s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0) continue;
        f(a, static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]), s);
      }
  };
  each([&](std::size_t a, std::size_t b, const double*) {
    const std::int32_t lo = std::min(p.id[a], p.id[b]);
    ++t.start[static_cast<std::size_t>(lo) + 1];
  });
  for (std::size_t k = 1; k < t.start.size(); ++k) t.start[k] += t.start[k - 1];
  t.partner.resize(static_cast<std::size_t>(t.start.back()));
  t.xi.resize(3 * t.partner.size());
  std::vector<std::int32_t> fill(t.start.begin(), t.start.end() - 1);
  each([&](std::size_t a, std::size_t b, const double* s) {
    const bool forward = p.id[a] < p.id[b];
    const std::int32_t lo = forward ? p.id[a] : p.id[b];
    const std::int32_t hi = forward ? p.id[b] : p.id[a];
    const auto slot = static_cast<std::size_t>(fill[static_cast<std::size_t>(lo)]++);
    t.partner[slot] = hi;
    const double sign = forward ? 1.0 : -1.0;
    for (int c = 0; c < 3; ++c) t.xi[3 * slot + static_cast<std::size_t>(c)] = sign * s[c];
  });
  return t;
}

}  // namespace

void build_neighbor_list(Particles& p, const Box& box, NeighborList& nl) {
  const std::size_t n = p.size();
  const HistoryTable hist = collect_history(p, nl);

  double rmax = 0.0, zmin = 0.0, zmax = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    rmax = std::max(rmax, p.radius[k]);
    zmin = k ? std::min(zmin, p.z[k]) : p.z[k];
    zmax = k ? std::max(zmax, p.z[k]) : p.z[k];
  }
  const double cut = 2.0 * rmax + nl.skin;  // largest pair cutoff
  const CellGrid g = make_cell_grid(box.length, box.width, zmin, zmax, cut);
  const std::size_t ncell = g.cells();

  // Counting sort by cell; the new order puts each cell's particles together.
  std::vector<std::int32_t> cell_of(n), cell_start(ncell + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    cell_of[k] = g.cell(p.x[k], p.y[k], p.z[k]);
    ++cell_start[static_cast<std::size_t>(cell_of[k]) + 1];
  }
  for (std::size_t c = 1; c <= ncell; ++c) cell_start[c] += cell_start[c - 1];
  std::vector<std::int32_t> order(n), fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
    order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[k])]++)] = static_cast<std::int32_t>(k);
  p.permute(order);
  for (std::size_t k = 0; k < n; ++k) {
    p.x0[k] = p.x[k];
    p.y0[k] = p.y[k];
    p.z0[k] = p.z[k];
  }

  const double L = box.length, W = box.width, hL = 0.5 * L, hW = 0.5 * W, skin = nl.skin;
  std::int32_t most_in_a_cell = 0;
  for (std::size_t c = 0; c < ncell; ++c) most_in_a_cell = std::max(most_in_a_cell, cell_start[c + 1] - cell_start[c]);
  const std::size_t most_partners = 27 * static_cast<std::size_t>(most_in_a_cell);  // per particle

  // One parallel region: each thread lists its own block of particles into a buffer of its own
  // (one walk over the cells: a counting pass first would walk them twice), the buffers are laid
  // end to end, and each thread fills its entries' reduced masses and carried springs.
  nl.start.assign(n + 1, 0);
  const int T = n >= 1024 ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<std::vector<std::int32_t>> partners(static_cast<std::size_t>(T));
#pragma omp parallel num_threads(T)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto [k0, k1] = thread_block(n, t, nt);
    const double *px = p.x.data(), *py = p.y.data(), *pz = p.z.data(), *pr = p.radius.data();
    const std::int32_t* cs = cell_start.data();
    std::vector<std::int32_t>& J = partners[t];
    std::size_t used = 0;
    // The stencil's particle ranges, found once per cell: the particles are sorted by cell.
    int stencil_of = -1, ranges = 0;
    std::int32_t from[27], to[27];
    for (std::size_t a = k0; a < k1; ++a) {
      if (J.size() < used + most_partners) J.resize(2 * (used + most_partners));
      std::int32_t* out = J.data() + used;
      std::size_t count = 0;
      const double xa = px[a], ya = py[a], za = pz[a], ra = pr[a] + skin;
      const int ca = g.cell(xa, ya, za);
      if (ca != stencil_of) {
        ranges = 0;
        for_each_stencil_cell(g, ca, [&](int jc) {
          from[ranges] = cs[jc];
          to[ranges] = cs[jc + 1];
          ++ranges;
        });
        stencil_of = ca;
      }
      // The partners b > a within the cut-off, in the stencil's distinct cells. Every candidate
      // is written to the next slot and kept only when listed: no branch on a pair's distance.
      for (int q = 0; q < ranges; ++q) {
        const std::int32_t b1 = to[q];
        for (std::int32_t b = std::max(from[q], static_cast<std::int32_t>(a + 1)); b < b1; ++b) {
          const double dx = min_image(xa - px[b], L, hL);
          const double dy = min_image(ya - py[b], W, hW);
          const double dz = za - pz[b];
          const double rc = ra + pr[b];
          out[count] = b;
          count += dx * dx + dy * dy + dz * dz < rc * rc ? 1 : 0;
        }
      }
      nl.start[a + 1] = static_cast<std::int32_t>(count);
      used += count;
    }
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t a = 1; a <= n; ++a) nl.start[a] += nl.start[a - 1];
      const auto total = static_cast<std::size_t>(nl.start[n]);
      nl.j.resize(total);
      nl.m_eff.resize(total);
      nl.xi.resize(3 * total);  // every entry is written below
    }
    std::copy(J.begin(), J.begin() + static_cast<std::ptrdiff_t>(used), nl.j.begin() + nl.start[k0]);
    for (std::size_t a = k0; a < k1; ++a) {
      for (auto e = static_cast<std::size_t>(nl.start[a]); e < static_cast<std::size_t>(nl.start[a + 1]); ++e) {
        const auto b = static_cast<std::size_t>(nl.j[e]);
        nl.m_eff[e] = reduced_mass(p.mass[a], p.mass[b]);
        const bool forward = p.id[a] < p.id[b];
        const auto lo = static_cast<std::size_t>(forward ? p.id[a] : p.id[b]);
        const std::int32_t hi = forward ? p.id[b] : p.id[a];
        double* xi = &nl.xi[3 * e];
        xi[0] = xi[1] = xi[2] = 0.0;
        carried_spring(hist.start.data(), hist.partner.data(), hist.xi.data(), static_cast<std::int32_t>(lo), hi,
                       forward ? 1.0 : -1.0, xi);
      }
    }
  }
  ++nl.builds;
}

std::vector<std::pair<std::int32_t, std::int32_t>> brute_force_pairs(const Particles& p, const Box& box,
                                                                      double extra) {
  std::vector<std::pair<std::int32_t, std::int32_t>> out;
  const double L = box.length, W = box.width;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      // Nearest image by rounding, independent of the list's min_image.
      double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b];
      dx -= L * std::round(dx / L);
      dy -= W * std::round(dy / W);
      const double dz = p.z[a] - p.z[b];
      const double rc = p.radius[a] + p.radius[b] + extra;
      if (dx * dx + dy * dy + dz * dz < rc * rc)
        out.emplace_back(std::min(p.id[a], p.id[b]), std::max(p.id[a], p.id[b]));
    }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<std::int32_t, std::int32_t>> listed_pairs(const Particles& p, const Box& box,
                                                                 const NeighborList& nl, double extra) {
  std::vector<std::pair<std::int32_t, std::int32_t>> out;
  const double L = box.length, W = box.width;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::int32_t e = nl.start[a]; e < nl.start[a + 1]; ++e) {
      const auto b = static_cast<std::size_t>(nl.j[static_cast<std::size_t>(e)]);
      const double dx = min_image(p.x[a] - p.x[b], L, 0.5 * L);
      const double dy = min_image(p.y[a] - p.y[b], W, 0.5 * W);
      const double dz = p.z[a] - p.z[b];
      const double rc = p.radius[a] + p.radius[b] + extra;
      if (dx * dx + dy * dy + dz * dz < rc * rc)
        out.emplace_back(std::min(p.id[a], p.id[b]), std::max(p.id[a], p.id[b]));
    }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace segflow::dem
