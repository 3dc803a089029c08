#include "dem/neighbor.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/integrator.hpp"

namespace segflow::dem {

std::size_t NeighborList::bytes() const {
  return start.capacity() * sizeof(std::int32_t) + j.capacity() * sizeof(std::int32_t) +
         m_eff.capacity() * sizeof(double) + xi.capacity() * sizeof(double);
}

namespace {

struct Grid {
  int nx = 1, ny = 1, nz = 1;
  double cx = 1.0, cy = 1.0, cz = 1.0, z0 = 0.0;
  int cell(double x, double y, double z) const {
    const int ix = std::min(nx - 1, std::max(0, static_cast<int>(x / cx)));
    const int iy = std::min(ny - 1, std::max(0, static_cast<int>(y / cy)));
    const int iz = std::min(nz - 1, std::max(0, static_cast<int>((z - z0) / cz)));
    return (iz * ny + iy) * nx + ix;
  }
};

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
  if (box.length < 2.0 * cut || box.width < 2.0 * cut)
    throw std::invalid_argument("periodic box " + std::to_string(box.length) + " x " + std::to_string(box.width) +
                                " m is narrower than twice the neighbour cutoff " + std::to_string(cut) + " m");
  Grid g;
  g.nx = std::max(1, static_cast<int>(box.length / cut));
  g.ny = std::max(1, static_cast<int>(box.width / cut));
  g.cx = box.length / g.nx;
  g.cy = box.width / g.ny;
  g.z0 = zmin;
  const double span = zmax - zmin;
  g.nz = std::max(1, std::min(1 << 16, static_cast<int>(span / cut)));
  g.cz = std::max(cut, span / g.nz);
  const auto ncell = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny) * static_cast<std::size_t>(g.nz);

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

  const double L = box.length, W = box.width, hL = 0.5 * L, hW = 0.5 * W;
  // Visits the partners b > a of particle a within the cutoff; neighbour cells deduplicated
  // so that boxes only one or two cells wide visit each cell once.
  auto for_partners = [&](std::size_t a, auto&& f) {
    const int c = g.cell(p.x[a], p.y[a], p.z[a]);
    const int ix = c % g.nx, iy = (c / g.nx) % g.ny, iz = c / (g.nx * g.ny);
    int seen[27];
    int nseen = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      const int jz = iz + dz;
      if (jz < 0 || jz >= g.nz) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jc = (jz * g.ny + (iy + dy + g.ny) % g.ny) * g.nx + (ix + dx + g.nx) % g.nx;
          bool dup = false;
          for (int q = 0; q < nseen; ++q) dup |= seen[q] == jc;
          if (dup) continue;
          seen[nseen++] = jc;
          for (std::int32_t b = std::max(cell_start[static_cast<std::size_t>(jc)], static_cast<std::int32_t>(a + 1));
               b < cell_start[static_cast<std::size_t>(jc) + 1]; ++b) {
            const auto bb = static_cast<std::size_t>(b);
            const double ddx = min_image(p.x[a] - p.x[bb], L, hL);
            const double ddy = min_image(p.y[a] - p.y[bb], W, hW);
            const double ddz = p.z[a] - p.z[bb];
            const double rc = p.radius[a] + p.radius[bb] + nl.skin;
            if (ddx * ddx + ddy * ddy + ddz * ddz < rc * rc) f(bb);
          }
        }
    }
  };

  // One walk over the cells: each thread lists its own block of particles into a buffer of its
  // own, then the buffers are laid end to end (a counting pass first would walk the cells twice).
  nl.start.assign(n + 1, 0);
  const int T = n >= 1024 ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<std::vector<std::int32_t>> partners(static_cast<std::size_t>(T));
  std::vector<std::size_t> block_begin(static_cast<std::size_t>(T) + 1, n);
#pragma omp parallel num_threads(T)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto [k0, k1] = thread_block(n, t, nt);
    block_begin[t] = k0;
    std::vector<std::int32_t>& J = partners[t];
    J.reserve(8 * (k1 - k0));
    for (std::size_t a = k0; a < k1; ++a) {
      const std::size_t before = J.size();
      for_partners(a, [&](std::size_t b) { J.push_back(static_cast<std::int32_t>(b)); });
      nl.start[a + 1] = static_cast<std::int32_t>(J.size() - before);
    }
  }
  for (std::size_t a = 1; a <= n; ++a) nl.start[a] += nl.start[a - 1];
  const auto total = static_cast<std::size_t>(nl.start[n]);
  nl.j.resize(total);
  nl.m_eff.resize(total);
  nl.xi.assign(3 * total, 0.0);
  for (std::size_t t = 0; t < partners.size(); ++t)
    if (!partners[t].empty())
      std::copy(partners[t].begin(), partners[t].end(),
                nl.j.begin() + nl.start[block_begin[t]]);
#pragma omp parallel for schedule(static) if (n >= 1024)
  for (std::size_t a = 0; a < n; ++a) {
    for (auto e = static_cast<std::size_t>(nl.start[a]); e < static_cast<std::size_t>(nl.start[a + 1]); ++e) {
      const auto b = static_cast<std::size_t>(nl.j[e]);
      nl.m_eff[e] = p.mass[a] * p.mass[b] / (p.mass[a] + p.mass[b]);
      const bool forward = p.id[a] < p.id[b];
      const auto lo = static_cast<std::size_t>(forward ? p.id[a] : p.id[b]);
      const std::int32_t hi = forward ? p.id[b] : p.id[a];
      for (std::int32_t q = hist.start[lo]; q < hist.start[lo + 1]; ++q)
        if (hist.partner[static_cast<std::size_t>(q)] == hi) {
          const double sign = forward ? 1.0 : -1.0;
          for (std::size_t c = 0; c < 3; ++c) nl.xi[3 * e + c] = sign * hist.xi[3 * static_cast<std::size_t>(q) + c];
          break;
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
