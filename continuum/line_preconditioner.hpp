// The line-implicit preconditioner shared by the time march (CVODE's Newton-Krylov) and the
// steady solver (KINSOL's), and the distance to steady state both use to stop.
#pragma once

#include <vector>

#include "continuum/terms.hpp"

namespace segflow::continuum {

// Collects the diagonal, the vertical (same column, adjacent) entries and the upstream (previous
// column, same row) entries of a Jacobian; `west` may be null.
class ColumnTridiagonalSink : public JacobianSink {
 public:
  ColumnTridiagonalSink(int nz, std::vector<double>& lo, std::vector<double>& di, std::vector<double>& up,
                        std::vector<double>* west = nullptr)
      : nz_(nz), lo_(lo), di_(di), up_(up), west_(west) {}
  void add(int r, int c, double v) override {
    if (r == c) di_[static_cast<std::size_t>(r)] += v;
    else if (r / nz_ == c / nz_ && c == r - 1) lo_[static_cast<std::size_t>(r)] += v;
    else if (r / nz_ == c / nz_ && c == r + 1) up_[static_cast<std::size_t>(r)] += v;
    else if (west_ && c == r - nz_) (*west_)[static_cast<std::size_t>(r)] += v;
  }

 private:
  int nz_;
  std::vector<double>&lo_, &di_, &up_;
  std::vector<double>* west_;
};

// Line-implicit preconditioner for Newton-Krylov in 2D: P = I - gamma (J_z + J_west), with J_z the
// vertical (segregation, diffusion, w-advection) part of the first-order Jacobian plus every
// diagonal term, and J_west its coupling to the upstream column (upwind advection, and the
// backward half of streamwise diffusion). P is block lower bidiagonal in columns, so it is solved
// exactly by one downstream sweep of Thomas solves: the stiff vertical physics and the streamwise
// transport are both inside it, and only the downstream half of x-diffusion and the second-order
// corrections are left to GMRES. The monotone first-order scheme makes each block an M-matrix,
// so Thomas needs no pivoting.
struct LinePreconditioner {
  int nx = 0, nz = 0;
  std::vector<double> lo, di, up, west;  // saved J_z and upstream coupling
  std::vector<double> cprime, inv_den;  // factors of I - gamma J_z
  void assemble(const Operator& m, const double* y, const std::vector<Term>& terms) {
    const std::size_t n = static_cast<std::size_t>(m.size());
    lo.assign(n, 0.0);
    di.assign(n, 0.0);
    up.assign(n, 0.0);
    west.assign(n, 0.0);
    ColumnTridiagonalSink sink(nz, lo, di, up, &west);
    m.jacobian(y, sink, terms);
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
  void solve(const double* r, double* z, double gamma) const {
    for (int i = 0; i < nx; ++i) {
      const std::size_t o = static_cast<std::size_t>(i) * static_cast<std::size_t>(nz);
      for (int j = 0; j < nz; ++j) {
        const std::size_t k = o + static_cast<std::size_t>(j);
        const double a = -gamma * lo[k];
        const double upstream = i > 0 ? gamma * west[k] * z[k - static_cast<std::size_t>(nz)] : 0.0;
        z[k] = (r[k] + upstream - (j == 0 ? 0.0 : a * z[k - 1])) * inv_den[k];
      }
      for (int j = nz - 2; j >= 0; --j) {
        const std::size_t k = o + static_cast<std::size_t>(j);
        z[k] -= cprime[k] * z[k + 1];
      }
    }
  }
};

// Distance to the steady state, estimated cell by cell as |dc/dt| over the cell's own relaxation
// rate |J_kk| (first-order Jacobian diagonal): a concentration, comparable across cells that relax
// at very different rates (the heap tail relaxes a thousand times slower than its head). Cells
// that do not evolve at all (J_kk = 0 and dc/dt = 0) are skipped.
double steady_distance(const Operator& model, const double* c, const std::vector<double>& f);

}  // namespace segflow::continuum
