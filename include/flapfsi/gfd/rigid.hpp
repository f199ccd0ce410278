// Stencils of rigid node clouds (DESIGN.md §3): a stencil whose centre and supports all move
// with one rigid part is fitted once in the part's frame P; after the part rotates by R_WP its
// world-frame weights follow without a new least-squares fit. The gradient is a vector,
// grad_W f = R_WP grad_P f, so per neighbour j
//   [w_dx w_dy w_dz]_W(j) = R_WP [w_dx w_dy w_dz]_P(j),
// and the Laplacian is rotation invariant, so its weights are unchanged. This is exact for the
// SVD-GFD fits (least_squares.hpp): a full Taylor basis of degree p spans a rotation-invariant
// polynomial space, the support radius and the Gaussian row weights depend on distances only,
// and column equilibration does not change a full-rank least-squares solution; a refit in the
// world frame with the same supports agrees to round-off. Translations change nothing.
// Stencils fitted in the world frame at a pose R_WP0 give the part-frame set as
// rotate_stencils(set_W0, R_WP0^T).
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/gfd/stencil.hpp"

namespace flapfsi::gfd {

/// World-frame copy of the 3-D stencils set_P (fitted on node positions in the part frame P)
/// for the part at rotation R_WP: gradient weights rotated, Laplacian weights, indices and
/// condition numbers copied. ConfigError for a 2-D set (use the Mat2 overload) or an R_WP that
/// is not orthogonal (|R^T R - I| > 1e-10).
StencilSet rotate_stencils(const StencilSet& set_P, const Mat3& R_WP);

/// The same for 2-D stencils and an in-plane rotation R_WP (2 x 2).
StencilSet rotate_stencils(const StencilSet& set_P, const Mat2& R_WP);

/// rotate_stencils into an existing set, reusing its storage (set_W becomes a rotated copy of
/// set_P whatever it held before), for the per-step update of a moving part.
void rotate_stencils(const StencilSet& set_P, const Mat3& R_WP, StencilSet& set_W);
void rotate_stencils(const StencilSet& set_P, const Mat2& R_WP, StencilSet& set_W);

}  // namespace flapfsi::gfd
