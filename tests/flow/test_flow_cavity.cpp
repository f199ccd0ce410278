// Lid-driven cavity at Re = 100 against Ghia, Ghia & Shin (1982) Tables I and II
// (copied to examples/validation/reference): maximum deviation on both centrelines below
// 0.01 lid velocities at 64 x 64 cells.
#include "catch.hpp"
#include "flow_cavity_util.hpp"

#include "flapfsi/flow/output.hpp"
#include "flapfsi/flow/projection.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace flapfsi;
using namespace flapfsi::flow;

namespace {
// (coordinate, value) of column `col` of a Ghia table.
std::vector<std::pair<double, double>> read_ghia(const std::string& file, int col) {
  std::ifstream f(std::string(FLAPFSI_TEST_DATA_DIR) + "/" + file);
  REQUIRE(f.good());
  std::vector<std::pair<double, double>> out;
  std::string line;
  bool header = true;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) { header = false; continue; }
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    out.emplace_back(v[0], v[static_cast<std::size_t>(col)]);
  }
  return out;
}
}  // namespace

TEST_CASE("Lid-driven cavity Re = 100 matches Ghia et al. (1982) on both centrelines") {
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.cfl = 0.5;
  prm.tolerance = 1e-7;
  ProjectionSolver s(make_box_grid(flapfsi_test::cavity_box(64)), prm);
  s.initialise([](const Vec3&, double) { return Vec3::Zero(); });
  // March to the steady state: max |Δu| per unit time below 1e-4.
  double rate = 1.0;
  while (s.state().t < 40.0 && rate > 1e-4) {
    const VecX u0 = s.state().u[0], v0 = s.state().u[1];
    s.step();
    rate = std::max((s.state().u[0] - u0).cwiseAbs().maxCoeff(), (s.state().u[1] - v0).cwiseAbs().maxCoeff()) / s.dt();
  }
  std::printf("cavity Re=100: steady at t = %.2f after %ld steps (rate %.2e)\n", s.state().t,
              s.state().step, rate);
  REQUIRE(rate <= 1e-4);
  const auto u_line = sample_line(s, 1, Vec3(0.5, 0.0, 0.0), 0);
  const auto v_line = sample_line(s, 0, Vec3(0.0, 0.5, 0.0), 1);
  double du = 0.0, dv = 0.0;
  for (const auto& [y, u] : read_ghia("ghia1982_cavity2d_u_vertical_centreline.csv", 1))
    du = std::max(du, std::abs(interpolate(u_line, y) - u));
  for (const auto& [x, v] : read_ghia("ghia1982_cavity2d_v_horizontal_centreline.csv", 1))
    dv = std::max(dv, std::abs(interpolate(v_line, x) - v));
  std::printf("cavity Re=100: max deviation from Ghia: u %.4f, v %.4f (lid units)\n", du, dv);
  CHECK(du < 0.01);
  CHECK(dv < 0.01);
  // Mass conservation: the net flux through the walls is zero by construction; the discrete
  // divergence of the steady field is a truncation-size quantity.
  const VecX div = s.divergence();
  double dmax = 0.0;
  for (Index i = 0; i < s.grid().size(); ++i)
    if (s.grid().role[static_cast<std::size_t>(i)] == NodeRole::fluid) dmax = std::max(dmax, std::abs(div[i]));
  std::printf("cavity Re=100: max |div u| on fluid nodes %.3e\n", dmax);
  CHECK(dmax < 0.05);
}
