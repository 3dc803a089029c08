// SUNDIALS matrices from the Operator: sinks that add its Jacobian entries to a band (1D) or CSR
// (2D) matrix, the CSR pattern of the stencils, and the coloured difference-quotient Jacobian of
// the full reconstructed scheme.
#pragma once

#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <stdexcept>

#include <vector>

#include "continuum/terms.hpp"

namespace segflow::continuum {

class BandSink : public JacobianSink {
 public:
  BandSink(SUNMatrix J, double scale) : J_(J), scale_(scale) {}
  void add(int r, int c, double v) override { SM_ELEMENT_B(J_, r, c) += scale_ * v; }

 private:
  SUNMatrix J_;
  double scale_;
};

// CSR pattern of the cross stencil of radius r (r = 1: the 5-point first-order scheme; r = 2: the
// reconstructed fluxes, which reach two cells along the row and the column). add() finds the entry
// in its row (at most 9 to scan).
class SparsePattern {
 public:
  SparsePattern(const Grid& g, int radius) : g_(g), radius_(radius) {
    ptr_.push_back(0);
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.nz; ++j) {
        for (int di = -radius; di < 0; ++di)
          if (i + di >= 0) idx_.push_back(g.index(i + di, j));
        for (int dj = -radius; dj <= radius; ++dj)
          if (j + dj >= 0 && j + dj < g.nz) idx_.push_back(g.index(i, j + dj));
        for (int di = 1; di <= radius; ++di)
          if (i + di < g.nx) idx_.push_back(g.index(i + di, j));
        ptr_.push_back(static_cast<int>(idx_.size()));
      }
  }
  std::size_t nnz() const { return idx_.size(); }
  int radius() const { return radius_; }
  const Grid& grid() const { return g_; }
  void install(SUNMatrix J) const {
    sunindextype* p = SUNSparseMatrix_IndexPointers(J);
    sunindextype* ix = SUNSparseMatrix_IndexValues(J);
    for (std::size_t k = 0; k < ptr_.size(); ++k) p[k] = ptr_[k];
    for (std::size_t k = 0; k < idx_.size(); ++k) ix[k] = idx_[k];
    std::fill(SUNSparseMatrix_Data(J), SUNSparseMatrix_Data(J) + idx_.size(), 0.0);
  }
  int position(int r, int c) const {
    for (int k = ptr_[static_cast<std::size_t>(r)]; k < ptr_[static_cast<std::size_t>(r) + 1]; ++k)
      if (idx_[static_cast<std::size_t>(k)] == c) return k;
    return -1;
  }

 private:
  Grid g_;
  int radius_;
  std::vector<int> ptr_, idx_;
};

class SparseSink : public JacobianSink {
 public:
  SparseSink(SUNMatrix J, const SparsePattern& p, double scale) : data_(SUNSparseMatrix_Data(J)), p_(p), scale_(scale) {}
  void add(int r, int c, double v) override {
    const int k = p_.position(r, c);
    if (k < 0) throw std::logic_error("continuum: Jacobian entry outside the 5-point pattern");
    data_[k] += scale_ * v;
  }

 private:
  double* data_;
  const SparsePattern& p_;
  double scale_;
};

struct DqScratch {
  std::vector<double> f0, f1, y1, colsum;
};

// Coloured difference quotients of the full (reconstructed) right-hand side on the radius-2 cross
// stencil: cells sharing a colour never feed the same row, so one perturbed evaluation per colour
// fills their columns. colour = (i + 5 j) mod 13 separates any two cells whose crosses overlap
// (same row or column within 4 cells, or both offsets within 2); a column uses j mod 5.
// `terms`: those differenced; `pattern`: the 2D CSR pattern (null: a 1D band matrix); `closed`:
// every column of the exact Jacobian sums to zero (Operator::closed_domain), restored on the
// diagonal.
void coloured_dq_jacobian(const Operator& model, const std::vector<Term>& terms, const double* y, SUNMatrix J,
                          const SparsePattern* pattern, bool closed, DqScratch& scratch);

}  // namespace segflow::continuum
