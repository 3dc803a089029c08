#include "continuum/terms.hpp"

#include "continuum/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace segflow::continuum {

const char* term_name(Term t) {
  switch (t) {
    case Term::advection: return "advection";
    case Term::segregation: return "segregation";
    case Term::diffusion: return "diffusion";
  }
  return "?";
}

const char* reconstruction_name(Reconstruction r) {
  switch (r) {
    case Reconstruction::upwind: return "upwind";
    case Reconstruction::minmod: return "minmod";
    case Reconstruction::vanleer: return "vanleer";
    case Reconstruction::mc: return "mc";
  }
  return "?";
}

Reconstruction reconstruction_from_name(const std::string& s) {
  for (Reconstruction r : {Reconstruction::upwind, Reconstruction::minmod, Reconstruction::vanleer, Reconstruction::mc})
    if (s == reconstruction_name(r)) return r;
  throw std::invalid_argument("unknown reconstruction '" + s + "' (allowed: upwind, minmod, vanleer, mc)");
}

const char* integrator_name(Integrator i) {
  switch (i) {
    case Integrator::bdf: return "bdf";
    case Integrator::imex: return "imex";
    case Integrator::erk: return "erk";
  }
  return "?";
}

Integrator integrator_from_name(const std::string& s) {
  for (Integrator i : {Integrator::bdf, Integrator::imex, Integrator::erk})
    if (s == integrator_name(i)) return i;
  throw std::invalid_argument("unknown integrator '" + s + "' (allowed: bdf, imex, erk)");
}

const char* steady_method_name(SteadyMethod m) { return m == SteadyMethod::newton ? "newton" : "march"; }

SteadyMethod steady_method_from_name(const std::string& s) {
  for (SteadyMethod m : {SteadyMethod::newton, SteadyMethod::march})
    if (s == steady_method_name(m)) return m;
  throw std::invalid_argument("unknown steady method '" + s + "' (allowed: newton, march)");
}

Operator::Operator(Physics physics, const closures::Closure& closure, Reconstruction reconstruction)
    : phys_(std::move(physics)), flux_(closure, phys_.drag_weight), recon_(reconstruction) {
  for (Term x : {Term::advection, Term::segregation, Term::diffusion})
    if (phys_.has(x)) listed_.push_back(x);
  const Grid& g = phys_.grid;
  slope_.assign(static_cast<std::size_t>(std::max(g.nx, g.nz)), 0.0);
  const std::size_t nzf = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.nz + 1);
  const std::size_t nxf = static_cast<std::size_t>(g.nx + 1) * static_cast<std::size_t>(g.nz);
  auto need = [](const std::vector<double>& v, std::size_t n, const char* what) {
    if (!v.empty() && v.size() != n) throw std::invalid_argument(std::string("continuum: ") + what + " has the wrong size");
  };
  need(phys_.K_z, nzf, "K_z");
  need(phys_.D_z, nzf, "D_z");
  need(phys_.w_z, nzf, "w_z");
  need(phys_.u_x, nxf, "u_x");
  need(phys_.D_x, nxf, "D_x");
}

std::vector<Term> Operator::listed_terms() const { return listed_; }

double Operator::limited(double back, double fwd) const {
  if (back * fwd <= 0.0) return 0.0;
  switch (recon_) {
    case Reconstruction::upwind: return 0.0;
    case Reconstruction::minmod: return std::fabs(back) < std::fabs(fwd) ? back : fwd;
    case Reconstruction::vanleer: return 2.0 * back * fwd / (back + fwd);
    case Reconstruction::mc: {
      const double s = back > 0.0 ? 1.0 : -1.0;
      return s * std::min({2.0 * std::fabs(back), 2.0 * std::fabs(fwd), 0.5 * std::fabs(back + fwd)});
    }
  }
  return 0.0;
}

namespace {

// End cells have one neighbour: take the one-sided difference, bounded so that the linear
// reconstruction stays inside [0, 1] over the cell (|slope|/2 <= min(c, 1 - c)). That keeps the
// scheme second order up to a wall where the profile is smooth, and positive: a wall cell that
// empties (c -> 0) or fills (c -> 1) stops sending flux through its one open face.
double bounded_end_slope(double c_end, double c_next) {
  const double d = c_next - c_end;
  const double cap = 2.0 * std::max(0.0, std::min(c_end, 1.0 - c_end));
  return d > 0.0 ? std::min(d, cap) : -std::min(-d, cap);
}

}  // namespace

// Slopes of one column (limited in the interior, bounded one-sided at the two ends).
void Operator::column_slopes(const double* c, int i) const {
  const Grid& g = phys_.grid;
  const double* col = c + g.index(i, 0);
  const int n = g.nz;
  if (recon_ == Reconstruction::upwind || n < 2) {
    std::fill(slope_.begin(), slope_.begin() + n, 0.0);
    return;
  }
  slope_[0] = bounded_end_slope(col[0], col[1]);
  for (int j = 1; j + 1 < n; ++j) slope_[static_cast<std::size_t>(j)] = limited(col[j] - col[j - 1], col[j + 1] - col[j]);
  slope_[static_cast<std::size_t>(n - 1)] = -bounded_end_slope(col[n - 1], col[n - 2]);
}

void Operator::row_slopes(const double* c, int j) const {
  const Grid& g = phys_.grid;
  const int n = g.nx;
  auto at = [&](int i) { return c[g.index(i, j)]; };
  if (recon_ == Reconstruction::upwind || n < 2) {
    std::fill(slope_.begin(), slope_.begin() + n, 0.0);
    return;
  }
  slope_[0] = 0.0;  // the inflow cell: first order next to the imposed inflow state
  for (int i = 1; i + 1 < n; ++i) slope_[static_cast<std::size_t>(i)] = limited(at(i) - at(i - 1), at(i + 1) - at(i));
  slope_[static_cast<std::size_t>(n - 1)] = -bounded_end_slope(at(n - 1), at(n - 2));
}

namespace {

// The terms as units: what rhs() and jacobian() dispatch to, listed once.
struct TermUnit {
  void (Operator::*rhs)(const double*, double*) const;
  void (Operator::*jac)(const double*, JacobianSink&) const;
};
const TermUnit& unit(Term t) {
  static const TermUnit units[3] = {
      {&Operator::add_advection, &Operator::jac_advection},      // Term::advection
      {&Operator::add_segregation, &Operator::jac_segregation},  // Term::segregation
      {&Operator::add_diffusion, &Operator::jac_diffusion},      // Term::diffusion
  };
  return units[static_cast<int>(t)];
}

}  // namespace

void Operator::rhs(const double* c, double* dcdt, const std::vector<Term>& which) const {
  std::fill(dcdt, dcdt + size(), 0.0);
  const std::vector<Term>& terms = which.empty() ? listed_ : which;  // no copy: this is the RHS
  for (Term t : terms) {
    if (!phys_.has(t)) continue;  // never evaluate what the scene did not list
    ++counters_.rhs[static_cast<std::size_t>(t)];
    (this->*unit(t).rhs)(c, dcdt);
  }
}

void Operator::jacobian(const double* c, JacobianSink& sink, const std::vector<Term>& which) const {
  const std::vector<Term>& terms = which.empty() ? listed_ : which;
  for (Term t : terms) {
    if (!phys_.has(t)) continue;
    ++counters_.jac[static_cast<std::size_t>(t)];
    (this->*unit(t).jac)(c, sink);
  }
}

void Operator::add_segregation(const double* c, double* dcdt) const {
  const Grid& g = phys_.grid;
  const double inv_dz = 1.0 / g.dz();
  for (int i = 0; i < g.nx; ++i) {
    column_slopes(c, i);
    const double* col = c + g.index(i, 0);
    double* out = dcdt + g.index(i, 0);
    const double* K = phys_.K_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
    // Faces 0 and nz are walls or the free surface: no segregation flux crosses them.
    for (int j = 1; j < g.nz; ++j) {
      const double lower = col[j - 1] + 0.5 * slope_[static_cast<std::size_t>(j - 1)];
      const double upper = col[j] - 0.5 * slope_[static_cast<std::size_t>(j)];
      const double phi = K[j] * flux_.flux(lower, upper) * inv_dz;
      out[j - 1] -= phi;
      out[j] += phi;
    }
  }
}

void Operator::jac_segregation(const double* c, JacobianSink& sink) const {
  const Grid& g = phys_.grid;
  const double inv_dz = 1.0 / g.dz();
  for (int i = 0; i < g.nx; ++i) {
    const double* K = phys_.K_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
    for (int j = 1; j < g.nz; ++j) {
      const int a = g.index(i, j - 1), b = g.index(i, j);
      const double da = K[j] * flux_.dflux_dlower(c[a]) * inv_dz, db = K[j] * flux_.dflux_dupper(c[b]) * inv_dz;
      sink.add(a, a, -da);
      sink.add(a, b, -db);
      sink.add(b, a, da);
      sink.add(b, b, db);
    }
  }
}

void Operator::add_diffusion(const double* c, double* dcdt) const {
  const Grid& g = phys_.grid;
  const double inv_dz2 = 1.0 / (g.dz() * g.dz());
  for (int i = 0; i < g.nx; ++i) {
    const double* col = c + g.index(i, 0);
    double* out = dcdt + g.index(i, 0);
    const double* D = phys_.D_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
    for (int j = 1; j < g.nz; ++j) {
      const double phi = -D[j] * (col[j] - col[j - 1]) * inv_dz2;
      out[j - 1] -= phi;
      out[j] += phi;
    }
  }
  if (!phys_.has_x_flux || phys_.D_x.empty()) return;
  const double inv_dx2 = 1.0 / (g.dx() * g.dx());
  for (int i = 1; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const int a = g.index(i - 1, j), b = g.index(i, j);
      const double phi = -phys_.D_x[static_cast<std::size_t>(g.index(i, j))] * (c[b] - c[a]) * inv_dx2;
      dcdt[a] -= phi;
      dcdt[b] += phi;
    }
}

void Operator::jac_diffusion(const double*, JacobianSink& sink) const {
  const Grid& g = phys_.grid;
  const double inv_dz2 = 1.0 / (g.dz() * g.dz());
  for (int i = 0; i < g.nx; ++i) {
    const double* D = phys_.D_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
    for (int j = 1; j < g.nz; ++j) {
      const int a = g.index(i, j - 1), b = g.index(i, j);
      const double k = D[j] * inv_dz2;
      sink.add(a, a, -k);
      sink.add(a, b, k);
      sink.add(b, a, k);
      sink.add(b, b, -k);
    }
  }
  if (!phys_.has_x_flux || phys_.D_x.empty()) return;
  const double inv_dx2 = 1.0 / (g.dx() * g.dx());
  for (int i = 1; i < g.nx; ++i)
    for (int j = 0; j < g.nz; ++j) {
      const int a = g.index(i - 1, j), b = g.index(i, j);
      const double k = phys_.D_x[static_cast<std::size_t>(g.index(i, j))] * inv_dx2;
      sink.add(a, a, -k);
      sink.add(a, b, k);
      sink.add(b, a, k);
      sink.add(b, b, -k);
    }
}

void Operator::add_advection(const double* c, double* dcdt) const {
  const Grid& g = phys_.grid;
  const double inv_dz = 1.0 / g.dz();
  if (!phys_.w_z.empty()) {
    for (int i = 0; i < g.nx; ++i) {
      column_slopes(c, i);
      const double* col = c + g.index(i, 0);
      double* out = dcdt + g.index(i, 0);
      const double* w = phys_.w_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
      for (int j = 1; j < g.nz; ++j) {
        const double state = w[j] > 0.0 ? col[j - 1] + 0.5 * slope_[static_cast<std::size_t>(j - 1)]
                                        : col[j] - 0.5 * slope_[static_cast<std::size_t>(j)];
        const double phi = w[j] * state * inv_dz;
        out[j - 1] -= phi;
        out[j] += phi;
      }
    }
  }
  // The boundary faces (boundary.hpp): the inflow's state in, the cells' values out (the heap's
  // flowing layer deposits into the bed through its open bottom).
  for_each_boundary_face(phys_, [&](const BoundaryFace& b) {
    dcdt[b.cell] += inward_flux(b, c[b.cell], phys_.inflow_c) * b.inv_spacing;
  });
  if (!phys_.has_x_flux || phys_.u_x.empty()) return;
  const double inv_dx = 1.0 / g.dx();
  for (int j = 0; j < g.nz; ++j) {
    row_slopes(c, j);
    for (int i = 1; i < g.nx; ++i) {
      const double u = phys_.u_x[static_cast<std::size_t>(g.index(i, j))];
      if (u == 0.0) continue;
      const int a = g.index(i - 1, j), b = g.index(i, j);
      const double state = u > 0.0 ? c[a] + 0.5 * slope_[static_cast<std::size_t>(i - 1)]
                                   : c[b] - 0.5 * slope_[static_cast<std::size_t>(i)];
      const double phi = u * state * inv_dx;
      dcdt[a] -= phi;
      dcdt[b] += phi;
    }
  }
}

void Operator::jac_advection(const double*, JacobianSink& sink) const {
  const Grid& g = phys_.grid;
  const double inv_dz = 1.0 / g.dz();
  if (!phys_.w_z.empty()) {
    for (int i = 0; i < g.nx; ++i) {
      const double* w = phys_.w_z.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(g.nz + 1);
      for (int j = 1; j < g.nz; ++j) {
        const int a = g.index(i, j - 1), b = g.index(i, j);
        const int up = w[j] > 0.0 ? a : b;
        const double k = w[j] * inv_dz;
        sink.add(a, up, -k);
        sink.add(b, up, k);
      }
    }
  }
  for_each_boundary_face(phys_, [&](const BoundaryFace& b) {
    const double k = inward_flux_derivative(b);
    if (k != 0.0) sink.add(b.cell, b.cell, k * b.inv_spacing);
  });
  if (!phys_.has_x_flux || phys_.u_x.empty()) return;
  const double inv_dx = 1.0 / g.dx();
  for (int j = 0; j < g.nz; ++j)
    for (int i = 1; i < g.nx; ++i) {
      const double u = phys_.u_x[static_cast<std::size_t>(g.index(i, j))];
      if (u == 0.0) continue;
      const int a = g.index(i - 1, j), b = g.index(i, j);
      const int up = u > 0.0 ? a : b;
      sink.add(a, up, -u * inv_dx);
      sink.add(b, up, u * inv_dx);
    }
}

double Operator::mass(const double* c) const {
  const Grid& g = phys_.grid;
  double s = 0.0;
  for (int k = 0; k < g.cells(); ++k) s += c[k];
  return s * g.dz() * (g.nx > 1 ? g.dx() : 1.0);
}

bool Operator::closed_domain() const {
  bool open = false;
  for_each_boundary_face(phys_, [&](const BoundaryFace&) { open = true; });
  return !open;
}

double Operator::boundary_inflow_rate(const double* c) const {
  double rate = 0.0;
  for_each_boundary_face(phys_, [&](const BoundaryFace& b) {
    rate += inward_flux(b, c[b.cell], phys_.inflow_c) * b.area;
  });
  return rate;
}

}  // namespace segflow::continuum
