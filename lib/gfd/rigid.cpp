// Rotation of rigid-cloud stencils from the part frame to the world frame.
#include "flapfsi/gfd/rigid.hpp"

#include "flapfsi/core/error.hpp"

namespace flapfsi::gfd {

namespace {

template <int D>
void rotate_into(const StencilSet& set_P, const Eigen::Matrix<double, D, D>& R_WP,
                 StencilSet& set_W) {
  FLAPFSI_CHECK(set_P.dim() == D, ConfigError,
                "rotate_stencils: a {}-D stencil set needs a {} x {} rotation, got {} x {}",
                set_P.dim(), set_P.dim(), set_P.dim(), D, D);
  FLAPFSI_CHECK(R_WP.allFinite() &&
                    (R_WP.transpose() * R_WP - Eigen::Matrix<double, D, D>::Identity())
                            .cwiseAbs()
                            .maxCoeff() <= 1e-10,
                ConfigError,
                "rotate_stencils: R_WP is not orthogonal (|R^T R - I| > 1e-10); pass the "
                "rotation of the part frame in the world frame");
  if (&set_W != &set_P) set_W = set_P;  // copy-assignment reuses set_W's storage
  const Operator grad[3] = {Operator::dx, Operator::dy, Operator::dz};
  double r[3][3] = {};
  for (int a = 0; a < D; ++a)
    for (int b = 0; b < D; ++b) r[a][b] = R_WP(a, b);
  for (Index row = 0; row < set_P.rows(); ++row) {
    const Index n = set_P.row_size(row);
    const double* wp[3];
    double* ww[3];
    for (int d = 0; d < D; ++d) {
      wp[d] = set_P.weights(row, grad[d]);
      ww[d] = set_W.mutable_weights(row, grad[d]);
    }
    for (Index j = 0; j < n; ++j) {
      double g[3] = {0.0, 0.0, 0.0};
      for (int d = 0; d < D; ++d) g[d] = wp[d][j];
      for (int a = 0; a < D; ++a) {
        double s = 0.0;
        for (int b = 0; b < D; ++b) s += r[a][b] * g[b];
        ww[a][j] = s;
      }
    }
  }
}

}  // namespace

StencilSet rotate_stencils(const StencilSet& set_P, const Mat3& R_WP) {
  StencilSet out(set_P.dim());
  rotate_into<3>(set_P, R_WP, out);
  return out;
}

StencilSet rotate_stencils(const StencilSet& set_P, const Mat2& R_WP) {
  StencilSet out(set_P.dim());
  rotate_into<2>(set_P, R_WP, out);
  return out;
}

void rotate_stencils(const StencilSet& set_P, const Mat3& R_WP, StencilSet& set_W) {
  FLAPFSI_CHECK(&set_W != &set_P, ConfigError,
                "rotate_stencils: set_W must not be set_P (rotating twice compounds the rotation)");
  rotate_into<3>(set_P, R_WP, set_W);
}

void rotate_stencils(const StencilSet& set_P, const Mat2& R_WP, StencilSet& set_W) {
  FLAPFSI_CHECK(&set_W != &set_P, ConfigError,
                "rotate_stencils: set_W must not be set_P (rotating twice compounds the rotation)");
  rotate_into<2>(set_P, R_WP, set_W);
}

}  // namespace flapfsi::gfd
