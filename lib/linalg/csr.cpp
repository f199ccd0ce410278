#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/operator.hpp"

#include <algorithm>
#include <climits>

namespace flapfsi::linalg {

HostCsr csr_from_triplets(Index rows, Index cols, const std::vector<Triplet>& triplets) {
  FLAPFSI_CHECK(rows > 0 && cols > 0 && rows < INT_MAX && cols < INT_MAX, DimensionError,
                "csr_from_triplets: expected 0 < rows, cols < {}, got {} x {}", INT_MAX, rows, cols);
  FLAPFSI_CHECK(triplets.size() < static_cast<size_t>(INT_MAX), DimensionError,
                "csr_from_triplets: {} entries exceed the 32-bit index range; split the system",
                triplets.size());
  std::vector<Triplet> t = triplets;
  for (const Triplet& e : t) {
    FLAPFSI_CHECK(e.row >= 0 && e.row < rows && e.col >= 0 && e.col < cols, DimensionError,
                  "csr_from_triplets: entry ({}, {}) lies outside the {} x {} matrix; expected "
                  "0-based indices",
                  e.row, e.col, rows, cols);
  }
  std::sort(t.begin(), t.end(), [](const Triplet& a, const Triplet& b) {
    return a.row != b.row ? a.row < b.row : a.col < b.col;
  });
  HostCsr A;
  A.rows = rows;
  A.cols = cols;
  A.rowptr.assign(static_cast<size_t>(rows) + 1, 0);
  for (size_t k = 0; k < t.size(); ++k) {
    if (k > 0 && t[k].row == t[k - 1].row && t[k].col == t[k - 1].col) {
      A.values.back() += t[k].value;
      continue;
    }
    A.colind.push_back(static_cast<int>(t[k].col));
    A.values.push_back(t[k].value);
    A.rowptr[static_cast<size_t>(t[k].row) + 1]++;
  }
  for (Index i = 0; i < rows; ++i) A.rowptr[i + 1] += A.rowptr[i];
  return A;
}

std::vector<double> HostCsr::multiply(const std::vector<double>& x) const {
  FLAPFSI_CHECK(static_cast<Index>(x.size()) == cols, DimensionError,
                "HostCsr::multiply: expected a vector of {} entries, got {}", cols, x.size());
  std::vector<double> y(static_cast<size_t>(rows), 0.0);
  for (Index i = 0; i < rows; ++i) {
    double s = 0.0;
    for (int k = rowptr[i]; k < rowptr[i + 1]; ++k) s += values[k] * x[colind[k]];
    y[i] = s;
  }
  return y;
}

HostCsr remove_row_and_column(const HostCsr& A, Index k) {
  FLAPFSI_CHECK(A.rows == A.cols && A.rows > 1 && k >= 0 && k < A.rows, DimensionError,
                "remove_row_and_column: expected a square matrix larger than 1 x 1 and 0 <= k < "
                "{}, got {} x {} and k = {}",
                A.rows, A.rows, A.cols, k);
  HostCsr B;
  B.rows = B.cols = A.rows - 1;
  B.rowptr.push_back(0);
  for (Index i = 0; i < A.rows; ++i) {
    if (i == k) continue;
    for (int p = A.rowptr[i]; p < A.rowptr[i + 1]; ++p) {
      const int j = A.colind[p];
      if (j == k) continue;
      B.colind.push_back(j > k ? j - 1 : j);
      B.values.push_back(A.values[p]);
    }
    B.rowptr.push_back(static_cast<int>(B.colind.size()));
  }
  return B;
}

}  // namespace flapfsi::linalg
