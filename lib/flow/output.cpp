// VTK XML and CSV output of flow fields.
#include "flapfsi/flow/output.hpp"

#include "flapfsi/core/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace flapfsi::flow {

namespace {
std::ofstream open_or_throw(const std::string& path) {
  std::ofstream f(path);
  FLAPFSI_CHECK(f.good(), ConfigError,
                "cannot write '{}': check that the folder exists and is writable", path);
  f.precision(12);
  return f;
}
}  // namespace

void write_vtu(const std::string& path, const ProjectionSolver& solver) {
  const FlowGrid& g = solver.grid();
  const FlowState& s = solver.state();
  const Index n = g.size();
  const VecX div = solver.divergence();
  const std::string tmp = path + ".partial";
  {
    std::ofstream f = open_or_throw(tmp);
    f << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n<UnstructuredGrid>\n"
      << "<FieldData><DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" "
         "format=\"ascii\">"
      << s.t << "</DataArray></FieldData>\n"
      << "<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) {
      const Vec3& x = g.x[static_cast<std::size_t>(i)];
      f << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
    }
    f << "</DataArray></Points>\n<Cells>\n"
      << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << i << '\n';
    f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << i + 1 << '\n';
    f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << "1\n";  // VTK_VERTEX
    f << "</DataArray>\n</Cells>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n"
      << "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << s.u[0][i] << ' ' << s.u[1][i] << ' ' << s.u[2][i] << '\n';
    f << "</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << s.p[i] << '\n';
    f << "</DataArray>\n<DataArray type=\"Float64\" Name=\"divergence\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << div[i] << '\n';
    f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"node_type\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << static_cast<int>(g.origin[static_cast<std::size_t>(i)]) << '\n';
    f << "</DataArray>\n<DataArray type=\"Int32\" Name=\"boundary\" format=\"ascii\">\n";
    for (Index i = 0; i < n; ++i) f << g.boundary_of[static_cast<std::size_t>(i)] << '\n';
    f << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    FLAPFSI_CHECK(f.good(), ConfigError, "writing '{}' failed (disk full?)", tmp);
  }
  FLAPFSI_CHECK(std::rename(tmp.c_str(), path.c_str()) == 0, ConfigError,
                "cannot rename '{}' to '{}'", tmp, path);
}

void PvdWriter::add(double t, const std::string& file) {
  entries_.emplace_back(t, file);
  std::ofstream f = open_or_throw(path_);
  f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
  for (const auto& e : entries_)
    f << "  <DataSet timestep=\"" << e.first << "\" file=\"" << e.second << "\"/>\n";
  f << "</Collection>\n</VTKFile>\n";
}

std::vector<Index> lattice_line(const FlowGrid& grid, int axis, const Vec3& point) {
  FLAPFSI_CHECK(axis >= 0 && axis < grid.dim, ConfigError,
                "lattice_line: axis must be 0..{}, got {}", grid.dim - 1, axis);
  const double h = grid.lattice.h;
  for (int d = 0; d < grid.dim; ++d) {
    if (d == axis) continue;
    const double m = (point[d] - grid.lattice.origin[d]) / h;
    FLAPFSI_CHECK(std::abs(m - std::round(m)) < 1e-6, ConfigError,
                  "lattice_line: the point's coordinate {} = {} is not on a lattice line (spacing "
                  "{}, origin {}); use an odd number of cells for a centreline",
                  d, point[d], h, grid.lattice.origin[d]);
  }
  std::vector<Index> out;
  for (Index i = 0; i < grid.size(); ++i) {
    if (grid.lattice_node[static_cast<std::size_t>(i)] < 0) continue;
    bool on = true;
    for (int d = 0; d < grid.dim && on; ++d)
      if (d != axis) on = std::abs(grid.x[static_cast<std::size_t>(i)][d] - point[d]) < 1e-6 * h;
    if (on) out.push_back(i);
  }
  std::sort(out.begin(), out.end(), [&](Index a, Index b) {
    return grid.x[static_cast<std::size_t>(a)][axis] < grid.x[static_cast<std::size_t>(b)][axis];
  });
  return out;
}

std::vector<std::pair<double, double>> sample_line(const ProjectionSolver& solver, int axis,
                                                   const Vec3& point, int component) {
  const auto nodes = lattice_line(solver.grid(), axis, point);
  std::vector<std::pair<double, double>> out;
  for (Index i : nodes)
    out.emplace_back(solver.grid().x[static_cast<std::size_t>(i)][axis],
                     solver.state().u[static_cast<std::size_t>(component)][i]);
  return out;
}

double interpolate(const std::vector<std::pair<double, double>>& t, double c) {
  FLAPFSI_CHECK(t.size() >= 2 && c >= t.front().first - 1e-12 && c <= t.back().first + 1e-12,
                ConfigError, "interpolate: {} is outside the table range [{}, {}]", c,
                t.empty() ? 0.0 : t.front().first, t.empty() ? 0.0 : t.back().first);
  auto it = std::lower_bound(t.begin(), t.end(), c,
                             [](const std::pair<double, double>& e, double v) { return e.first < v; });
  if (it == t.begin()) return it->second;
  if (it == t.end()) return t.back().second;
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double s = (c - a.first) / (b.first - a.first);
  return a.second + s * (b.second - a.second);
}

void write_pairs_csv(const std::string& path, const std::string& header,
                     const std::vector<std::pair<double, double>>& rows) {
  std::ofstream f = open_or_throw(path);
  f << header << '\n';
  for (const auto& r : rows) f << fmt::format("{:.10g},{:.10g}\n", r.first, r.second);
}

}  // namespace flapfsi::flow
