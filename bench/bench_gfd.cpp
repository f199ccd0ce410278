// Benchmark and convergence study of flapfsi::gfd (prints JSON):
//   cases[]   observed order of dx, dy, [dz], laplacian (RMS error over the nodes of the central
//             box [0.3, 0.7]^dim, manufactured f = sin(2.1x+0.3) cos(1.7y-0.2) exp(0.9z)), for
//             2-D / 3-D, 5 / 9 / 19-term bases, jittered (0.2 h) Cartesian nodes and random
//             quasi-uniform clouds (0.4 h jitter, shuffled); h = nominal spacing per refinement;
//             observed_order = least-squares slope of log(error) on log(h)
//   timings   stencil_build_60k_s: 60 000 3-D stencils, 19-term basis, 30 supports (k-d tree
//             build, neighbour search, selection, weights; default automatic method);
//             jacobi_svd_60k_s: the same with JacobiSVD for every fit; best of 3 each;
//             max_rel_weight_difference: max over stencils and operators of
//             max|w_fast - w_svd| / max|w_svd|; bytes_per_meshless_node: StencilSet storage.
// Options: --weighting none|gaussian, --supports N (default 0 = library default).
#include <flapfsi/gfd/builder.hpp>

#include <fmt/format.h>

#include "gfd_test_util.hpp"  // clouds and manufactured solution shared with the tests

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace flapfsi;
using namespace flapfsi::gfd;
using Clock = std::chrono::steady_clock;

namespace {

using gfd_test::make_cloud;
using gfd_test::Manufactured;
using gfd_test::observed_order;

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.6g}", i ? ", " : "", v[i]);
  return s + "]";
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  StencilOptions base;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--weighting")) {
      base.fit.weighting = std::strcmp(argv[i + 1], "none") ? Weighting::gaussian : Weighting::none;
    } else if (!std::strcmp(argv[i], "--supports")) {
      base.supports = std::stol(argv[i + 1]);
    }
  }
  const Manufactured m;
  std::vector<std::string> cases;
  for (int dim : {2, 3}) {
    const std::vector<Index> ns = dim == 2 ? std::vector<Index>{21, 41, 81, 161}
                                           : std::vector<Index>{17, 26, 40, 61};
    for (TaylorOrder order : {TaylorOrder::second, TaylorOrder::third}) {
      for (int random = 0; random < 2; ++random) {
        const std::vector<Operator> ops = node_operators(dim);
        std::vector<double> hs;
        std::vector<std::vector<double>> err(ops.size());
        for (Index n : ns) {
          const std::vector<Vec3> pts =
              make_cloud(dim, n, random ? 0.4 : 0.2, random != 0, 77u + static_cast<unsigned>(n));
          const NeighbourSearch cloud(pts, dim);
          std::vector<Index> nodes;
          for (std::size_t i = 0; i < pts.size(); ++i) {
            bool in = true;
            for (int d = 0; d < dim; ++d) in = in && pts[i][d] >= 0.3 && pts[i][d] <= 0.7;
            if (in) nodes.push_back(static_cast<Index>(i));
          }
          StencilOptions opt = base;
          opt.fit.dim = dim;
          opt.fit.order = order;
          const StencilSet set = build_stencils(cloud, nodes, opt);
          VecX f(static_cast<Index>(pts.size()));
          for (std::size_t i = 0; i < pts.size(); ++i) f[static_cast<Index>(i)] = m.f(pts[i]);
          hs.push_back(1.0 / static_cast<double>(n - 1));
          for (std::size_t o = 0; o < ops.size(); ++o) {
            const VecX a = set.apply(ops[o], f);
            double s = 0;
            for (Index r = 0; r < set.rows(); ++r) {
              const double d = a[r] - m.op(ops[o], pts[static_cast<std::size_t>(set.node(r))], dim);
              s += d * d;
            }
            err[o].push_back(std::sqrt(s / static_cast<double>(set.rows())));
          }
        }
        for (std::size_t o = 0; o < ops.size(); ++o) {
          cases.push_back(fmt::format(
              "    {{\"dim\": {}, \"basis_terms\": {}, \"cloud\": \"{}\", \"operator\": \"{}\", "
              "\"h\": {}, \"error\": {}, \"observed_order\": {:.3f}}}",
              dim, basis_terms(dim, order), random ? "random" : "jittered", to_string(ops[o]),
              list(hs), list(err[o]), observed_order(hs, err[o])));
        }
      }
    }
  }

  // Timings: 60 000 stencils out of a 40^3 random quasi-uniform cloud (boundary nodes too).
  const std::vector<Vec3> pts = make_cloud(3, 40, 0.4, true, 5u);
  std::vector<Index> nodes(60000);
  for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i] = static_cast<Index>(i);
  StencilOptions opt = base;
  opt.fit.dim = 3;
  opt.fit.order = TaylorOrder::third;
  const auto build = [&](FitMethod method, StencilSet& out, BuildReport& rep) {
    opt.fit.method = method;
    double best = 1e30;
    for (int rep_i = 0; rep_i < 3; ++rep_i) {
      const auto t0 = Clock::now();
      const NeighbourSearch cloud(pts, 3);
      out = build_stencils(cloud, nodes, opt, &rep);
      best = std::min(best, seconds_since(t0));
    }
    return best;
  };
  StencilSet fast(3), svd(3);
  BuildReport rf, rs;
  const double t_fast = build(FitMethod::automatic, fast, rf);
  const double t_svd = build(FitMethod::jacobi_svd, svd, rs);
  double worst = 0;
  for (Index r = 0; r < fast.rows(); ++r) {
    for (Operator op : node_operators(3)) {
      const double* a = fast.weights(r, op);
      const double* b = svd.weights(r, op);
      double scale = 0, diff = 0;
      for (Index j = 0; j < fast.row_size(r); ++j) {
        scale = std::max(scale, std::abs(b[j]));
        diff = std::max(diff, std::abs(a[j] - b[j]));
      }
      worst = std::max(worst, diff / scale);
    }
  }

  fmt::print("{{\n  \"cases\": [\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    fmt::print("{}{}\n", cases[i], i + 1 < cases.size() ? "," : "");
  }
  fmt::print("  ],\n  \"timings\": {{\n");
  fmt::print("    \"stencil_build_60k_s\": {:.4f},\n", t_fast);
  fmt::print("    \"jacobi_svd_60k_s\": {:.4f},\n", t_svd);
  fmt::print("    \"max_rel_weight_difference\": {:.3g},\n", worst);
  fmt::print("    \"bytes_per_meshless_node\": {:.1f},\n",
             static_cast<double>(fast.memory_bytes()) / static_cast<double>(fast.rows()));
  fmt::print("    \"fast_path_fraction\": {:.4f},\n",
             static_cast<double>(rf.normal_equations) / static_cast<double>(rf.stencils));
  fmt::print("    \"repaired_stencils\": {},\n", rf.repaired);
  fmt::print("    \"max_condition\": {:.3g},\n", rf.max_condition);
  fmt::print("    \"mean_supports\": {:.2f}\n", rf.mean_supports);
  fmt::print("  }}\n}}\n");
  return 0;
}
