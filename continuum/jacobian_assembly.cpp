#include "continuum/jacobian_assembly.hpp"

#include <cmath>

namespace segflow::continuum {

// Coloured difference quotients of the full (reconstructed) right-hand side on the radius-2 cross
// stencil: cells sharing a colour never feed the same row, so one perturbed evaluation per colour
// fills their columns. colour = (i + 5 j) mod 13 separates any two cells whose crosses overlap
// (same row or column within 4 cells, or both offsets within 2); a column uses j mod 5.
void coloured_dq_jacobian(const Operator& model, const std::vector<Term>& terms, const double* y, SUNMatrix J,
                          const SparsePattern* pattern, bool closed, DqScratch& cx) {
  const bool one_d = pattern == nullptr;
  const Grid& g = model.physics().grid;
  const int n = g.cells();
  const int colours = g.nx == 1 ? 5 : 13;
  auto colour = [&](int i, int j) { return g.nx == 1 ? j % 5 : (i + 5 * j) % 13; };
  cx.f0.resize(static_cast<std::size_t>(n));
  cx.f1.resize(static_cast<std::size_t>(n));
  cx.y1.assign(y, y + n);
  model.rhs(y, cx.f0.data(), terms);
  if (one_d) SUNMatZero(J);
  else pattern->install(J);
  const int r = 2;
  std::vector<double>& colsum = cx.colsum;
  colsum.assign(static_cast<std::size_t>(n), 0.0);
  auto set = [&](int row, int k, double v) {
    if (one_d) SM_ELEMENT_B(J, row, k) = v;
    else SUNSparseMatrix_Data(J)[pattern->position(row, k)] = v;
    colsum[static_cast<std::size_t>(k)] += v;
  };
  for (int col = 0; col < colours; ++col) {
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.nz; ++j)
        if (colour(i, j) == col) {
          const int k = g.index(i, j);
          cx.y1[static_cast<std::size_t>(k)] = y[k] + 1.5e-8 * std::max(std::fabs(y[k]), 1e-3);
        }
    model.rhs(cx.y1.data(), cx.f1.data(), terms);
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.nz; ++j) {
        if (colour(i, j) != col) continue;
        const int k = g.index(i, j);
        const double inc = cx.y1[static_cast<std::size_t>(k)] - y[k];
        auto put = [&](int row) {
          set(row, k, (cx.f1[static_cast<std::size_t>(row)] - cx.f0[static_cast<std::size_t>(row)]) / inc);
        };
        for (int d = -r; d <= r; ++d) {
          if (j + d >= 0 && j + d < g.nz) put(g.index(i, j + d));
          if (d != 0 && i + d >= 0 && i + d < g.nx) put(g.index(i + d, j));
        }
        cx.y1[static_cast<std::size_t>(k)] = y[k];
      }
  }
  // A closed domain conserves mass exactly, so every column of the exact Jacobian sums to zero.
  // Difference quotients miss that by round-off / increment (~1e-8 relative), enough for Newton to
  // leak mass at 1e-10; restore the zero sums on the diagonal, where the error is smallest.
  if (closed)
    for (int k = 0; k < n; ++k) {
      const double fix = -colsum[static_cast<std::size_t>(k)];
      if (one_d) SM_ELEMENT_B(J, k, k) += fix;
      else SUNSparseMatrix_Data(J)[pattern->position(k, k)] += fix;
    }
}

}  // namespace segflow::continuum
