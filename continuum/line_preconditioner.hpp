// The line-implicit preconditioner shared by the time march (CVODE's Newton-Krylov) and the
// steady solver (KINSOL's), and the distance to steady state both use to stop.
#pragma once

#include <algorithm>
#include <vector>

#include "continuum/terms.hpp"

namespace segflow::continuum {

// Collects the diagonal, the vertical (same column, adjacent) entries and the couplings to the
// previous (west) and next (east) column in the same row of a Jacobian; `west` and `east` may be
// null.
class ColumnTridiagonalSink : public JacobianSink {
 public:
  ColumnTridiagonalSink(int nz, std::vector<double>& lo, std::vector<double>& di, std::vector<double>& up,
                        std::vector<double>* west = nullptr, std::vector<double>* east = nullptr)
      : nz_(nz), lo_(lo), di_(di), up_(up), west_(west), east_(east) {}
  void add(int r, int c, double v) override {
    if (r == c) di_[static_cast<std::size_t>(r)] += v;
    else if (r / nz_ == c / nz_ && c == r - 1) lo_[static_cast<std::size_t>(r)] += v;
    else if (r / nz_ == c / nz_ && c == r + 1) up_[static_cast<std::size_t>(r)] += v;
    else if (west_ && c == r - nz_) (*west_)[static_cast<std::size_t>(r)] += v;
    else if (east_ && c == r + nz_) (*east_)[static_cast<std::size_t>(r)] += v;
  }

 private:
  int nz_;
  std::vector<double>&lo_, &di_, &up_;
  std::vector<double>*west_, *east_;
};

// Line-implicit preconditioner for Newton-Krylov in 2D, from the first-order Jacobian split by
// columns, I - gamma J = D - L - U: D = I - gamma J_z the block diagonal (vertical segregation,
// diffusion and w-advection of each column, plus every diagonal term), L = gamma J_west and
// U = gamma J_east the couplings to the neighbouring columns (upwind advection and streamwise
// diffusion). It is symmetric block Gauss-Seidel,
//   P = (D - L) D^-1 (D - U),
// applied as a downstream sweep (D - L) y = r and an upstream sweep (D - U) z = D y, each column a
// Thomas solve. Where every column's flow runs downstream (x increasing: the chute, the heap) the
// east coupling is streamwise diffusion alone and P is close to D - L, exact for the advection; a
// recirculating flow (the tumbler's layer runs back over its bed) needs both sweeps. The monotone
// first-order scheme makes each block an M-matrix, so Thomas needs no pivoting.
struct LinePreconditioner {
  int nx = 0, nz = 0;
  std::vector<double> lo, di, up, west, east;  // saved J_z and the column couplings
  bool has_east = false;
  std::vector<double> cprime, inv_den;  // factors of I - gamma J_z
  mutable std::vector<double> rhs;      // scratch of the upstream sweep
  void assemble(const Operator& m, const double* y, const std::vector<Term>& terms) {
    const std::size_t n = static_cast<std::size_t>(m.size());
    lo.assign(n, 0.0);
    di.assign(n, 0.0);
    up.assign(n, 0.0);
    west.assign(n, 0.0);
    east.assign(n, 0.0);
    ColumnTridiagonalSink sink(nz, lo, di, up, &west, &east);
    m.jacobian(y, sink, terms);
    has_east = std::any_of(east.begin(), east.end(), [](double v) { return v != 0.0; });
  }
  void factor(double gamma) {
    const std::size_t n = di.size();
    cprime.resize(n);
    inv_den.resize(n);
    for (int i = 0; i < nx; ++i) {
      const std::size_t o = static_cast<std::size_t>(i) * static_cast<std::size_t>(nz);
      for (int j = 0; j < nz; ++j) {
        const std::size_t k = o + static_cast<std::size_t>(j);
        const double b = 1.0 - gamma * di[k], a = -gamma * lo[k], c = -gamma * up[k];
        const double den = j == 0 ? b : b - a * cprime[k - 1];
        inv_den[k] = 1.0 / den;
        cprime[k] = c * inv_den[k];
      }
    }
  }
  // z = D_i^-1 b on column i (Thomas, with the factors above), in place of b
  void column_solve(int i, double* b, double gamma) const {
    const std::size_t o = static_cast<std::size_t>(i) * static_cast<std::size_t>(nz);
    for (int j = 0; j < nz; ++j) {
      const std::size_t k = o + static_cast<std::size_t>(j);
      b[k] = (b[k] + (j == 0 ? 0.0 : gamma * lo[k] * b[k - 1])) * inv_den[k];
    }
    for (int j = nz - 2; j >= 0; --j) {
      const std::size_t k = o + static_cast<std::size_t>(j);
      b[k] -= cprime[k] * b[k + 1];
    }
  }
  void solve(const double* r, double* z, double gamma) const {
    const std::size_t snz = static_cast<std::size_t>(nz);
    // downstream: (D - L) y = r
    for (int i = 0; i < nx; ++i) {
      const std::size_t o = static_cast<std::size_t>(i) * snz;
      for (std::size_t j = 0; j < snz; ++j) z[o + j] = r[o + j] + (i > 0 ? gamma * west[o + j] * z[o + j - snz] : 0.0);
      column_solve(i, z, gamma);
    }
    if (!has_east) return;
    // upstream: (D - U) z = D y, i.e. z_i = y_i + D_i^-1 (gamma E_i z_{i+1})
    rhs.assign(z, z + static_cast<std::size_t>(nx) * snz);
    for (int i = nx - 2; i >= 0; --i) {
      const std::size_t o = static_cast<std::size_t>(i) * snz;
      bool coupled = false;
      for (std::size_t j = 0; j < snz; ++j) {
        rhs[o + j] = gamma * east[o + j] * z[o + j + snz];
        coupled = coupled || rhs[o + j] != 0.0;
      }
      if (!coupled) continue;
      column_solve(i, rhs.data(), gamma);
      for (std::size_t j = 0; j < snz; ++j) z[o + j] += rhs[o + j];
    }
  }
};

// Distance to the steady state, estimated cell by cell as |dc/dt| over the cell's own relaxation
// rate |J_kk| (first-order Jacobian diagonal): a concentration, comparable across cells that relax
// at very different rates (the heap tail relaxes a thousand times slower than its head). Cells
// that do not evolve at all (J_kk = 0 and dc/dt = 0) are skipped.
double steady_distance(const Operator& model, const double* c, const std::vector<double>& f);
// The same from rates already at hand: relaxation_rates(c) = |J_kk| of the first-order Jacobian.
std::vector<double> relaxation_rates(const Operator& model, const double* c);
double steady_distance(const std::vector<double>& f, const std::vector<double>& rate);

}  // namespace segflow::continuum
