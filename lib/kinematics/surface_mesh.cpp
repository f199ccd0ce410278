// Triangulated surfaces: ellipsoid and thin-plate builders, integral properties, STL/OBJ export.
#include "flapfsi/kinematics/surface_mesh.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

namespace flapfsi::kinematics {

namespace {

void check_indices(const TriangleMesh& mesh, const char* who) {
  FLAPFSI_CHECK(mesh.triangles.size() == 0 || (mesh.triangles.minCoeff() >= 0 &&
                                               mesh.triangles.maxCoeff() < mesh.num_vertices()),
                DimensionError,
                "{}: triangle indices must lie in [0, {}) (the number of vertices), got indices "
                "in [{}, {}]; fix the triangles array or add the missing vertices",
                who, mesh.num_vertices(), mesh.triangles.minCoeff(), mesh.triangles.maxCoeff());
}

Vec3 corner(const TriangleMesh& mesh, Index t, int k) {
  return mesh.vertices.row(mesh.triangles(t, k)).transpose();
}

/// Twice the area vector of triangle t; its direction is the outward normal.
Vec3 area_vector2(const TriangleMesh& mesh, Index t) {
  const Vec3 a = corner(mesh, t, 0);
  return (corner(mesh, t, 1) - a).cross(corner(mesh, t, 2) - a);
}

double cross2(const Vec2& u, const Vec2& v) {
  return u.x() * v.y() - u.y() * v.x();
}
double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross2(b - a, c - a);
}

/// p on the closed segment [a, b], given that the three points are collinear.
bool within_box(const Vec2& a, const Vec2& b, const Vec2& p) {
  return p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) &&
         p.y() >= std::min(a.y(), b.y()) && p.y() <= std::max(a.y(), b.y());
}

/// Closed segments: touching counts as intersecting, since a planform whose boundary touches
/// itself cannot be extruded into a valid closed surface.
bool segments_intersect(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
  const double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  return (d1 == 0 && within_box(q1, q2, p1)) || (d2 == 0 && within_box(q1, q2, p2)) ||
         (d3 == 0 && within_box(p1, p2, q1)) || (d4 == 0 && within_box(p1, p2, q2));
}

/// Closed triangle test (points on an edge block the ear): otherwise a vertex lying on the
/// candidate diagonal would be left behind as a zero-area triangle.
bool in_closed_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return orient(a, b, p) >= 0 && orient(b, c, p) >= 0 && orient(c, a, p) >= 0;
}

/// Ear clipping of a simple counter-clockwise polygon given as indices into `pts`.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Vec2>& pts, std::vector<int> ring) {
  std::vector<std::array<int, 3>> tris;
  tris.reserve(ring.size() - 2);
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    bool clipped = false;
    for (std::size_t k = 0; k < m && !clipped; ++k) {
      const int i0 = ring[(k + m - 1) % m], i1 = ring[k], i2 = ring[(k + 1) % m];
      const Vec2 &a = pts[i0], &b = pts[i1], &c = pts[i2];
      if (orient(a, b, c) <= 0) continue;  // reflex or collinear: not an ear
      const bool blocked = std::any_of(ring.begin(), ring.end(), [&](int r) {
        return r != i0 && r != i1 && r != i2 && in_closed_triangle(pts[r], a, b, c);
      });
      if (blocked) continue;
      tris.push_back({i0, i1, i2});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    FLAPFSI_CHECK(clipped, NumericalError,
                  "make_thin_plate_mesh: ear clipping found no ear with {} vertices left; the "
                  "outline is probably nearly self-touching, simplify or resample it",
                  ring.size());
  }
  tris.push_back({ring[0], ring[1], ring[2]});
  return tris;
}

void check_semi_axis(double v, const char* name) {
  FLAPFSI_CHECK(std::isfinite(v) && v > 0.0, ConfigError,
                "make_ellipsoid_mesh: {} must be > 0 and finite, got {}; give the semi-axes of "
                "the body in metres",
                name, v);
}

std::ofstream open_for_writing(const std::string& path, const char* who) {
  std::ofstream out(path);
  FLAPFSI_CHECK(out.is_open(), Error,
                "{}: cannot open '{}' for writing; check that the directory exists and is "
                "writable",
                who, path);
  return out;
}

void finish_writing(std::ofstream& out, const std::string& path, const char* who) {
  out.close();
  FLAPFSI_CHECK(!out.fail(), Error, "{}: writing '{}' failed (disk full?); check the device", who,
                path);
}

}  // namespace

MeshVertices TriangleMesh::face_normals() const {
  check_indices(*this, "TriangleMesh::face_normals");
  MeshVertices n(num_triangles(), 3);
  for (Index t = 0; t < num_triangles(); ++t) {
    const Vec3 s = area_vector2(*this, t);
    const double len = s.norm();
    n.row(t).setZero();
    if (len > 0.0) n.row(t) = (s / len).transpose();
  }
  return n;
}

Eigen::VectorXd TriangleMesh::face_areas() const {
  check_indices(*this, "TriangleMesh::face_areas");
  Eigen::VectorXd areas(num_triangles());
  for (Index t = 0; t < num_triangles(); ++t) areas(t) = 0.5 * area_vector2(*this, t).norm();
  return areas;
}

double TriangleMesh::area() const {
  return face_areas().sum();
}

double TriangleMesh::signed_volume() const {
  check_indices(*this, "TriangleMesh::signed_volume");
  double six_v = 0.0;
  for (Index t = 0; t < num_triangles(); ++t) {
    six_v += corner(*this, t, 0).dot(corner(*this, t, 1).cross(corner(*this, t, 2)));
  }
  return six_v / 6.0;
}

Vec3 TriangleMesh::centroid_of_area() const {
  const Eigen::VectorXd areas = face_areas();
  const double total = areas.sum();
  FLAPFSI_CHECK(total > 0.0, NumericalError,
                "TriangleMesh::centroid_of_area: the mesh has zero area ({} triangles); build it "
                "with make_ellipsoid_mesh or make_thin_plate_mesh",
                num_triangles());
  Vec3 sum = Vec3::Zero();
  for (Index t = 0; t < num_triangles(); ++t) {
    sum += areas(t) * (corner(*this, t, 0) + corner(*this, t, 1) + corner(*this, t, 2)) / 3.0;
  }
  return sum / total;
}

bool TriangleMesh::is_closed_and_consistently_oriented() const {
  if (num_triangles() == 0) return false;
  if (triangles.minCoeff() < 0 || triangles.maxCoeff() >= num_vertices()) return false;
  // Consistent orientation means each directed edge occurs once and its reverse once too.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(static_cast<std::size_t>(3 * num_triangles()));
  for (Index t = 0; t < num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int u = triangles(t, k), v = triangles(t, (k + 1) % 3);
      if (u == v) return false;
      edges.emplace_back(u, v);
    }
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
  return std::all_of(edges.begin(), edges.end(), [&](const std::pair<int, int>& e) {
    return std::binary_search(edges.begin(), edges.end(), std::make_pair(e.second, e.first));
  });
}

TriangleMesh make_ellipsoid_mesh(double a_m, double b_m, double c_m, int n_lat, int n_lon) {
  check_semi_axis(a_m, "a_m");
  check_semi_axis(b_m, "b_m");
  check_semi_axis(c_m, "c_m");
  FLAPFSI_CHECK(n_lat >= 3, ConfigError,
                "make_ellipsoid_mesh: n_lat must be >= 3 latitude bands, got {}; use at least 3 "
                "(16 or more for a smooth body)",
                n_lat);
  FLAPFSI_CHECK(n_lon >= 3, ConfigError,
                "make_ellipsoid_mesh: n_lon must be >= 3 segments around the x axis, got {}; use "
                "at least 3 (32 or more for a smooth body)",
                n_lon);
  const long long n_vertices = 2 + static_cast<long long>(n_lat - 1) * n_lon;
  FLAPFSI_CHECK(2 * n_vertices < std::numeric_limits<int>::max(), ConfigError,
                "make_ellipsoid_mesh: n_lat = {} and n_lon = {} give {} vertices, too many for "
                "int indices; reduce the resolution",
                n_lat, n_lon, n_vertices);

  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Index>(n_vertices), 3);
  mesh.triangles.resize(2 * static_cast<Index>(n_lon) * (n_lat - 1), 3);
  const int north = 0, south = static_cast<int>(n_vertices) - 1;
  // Ring i = 1 .. n_lat-1 at polar angle theta_i from the +x pole; j around the x axis.
  auto ring_vertex = [n_lon](int i, int j) { return 1 + (i - 1) * n_lon + (j % n_lon); };
  mesh.vertices.row(north) << a_m, 0.0, 0.0;
  mesh.vertices.row(south) << -a_m, 0.0, 0.0;
  for (int i = 1; i < n_lat; ++i) {
    const double theta = pi * i / n_lat;
    for (int j = 0; j < n_lon; ++j) {
      const double phi = two_pi * j / n_lon;
      mesh.vertices.row(ring_vertex(i, j)) << a_m * std::cos(theta),
          b_m * std::sin(theta) * std::cos(phi), c_m * std::sin(theta) * std::sin(phi);
    }
  }
  // d/dtheta x d/dphi points outward, so (theta step, then phi step) is counter-clockwise.
  Index t = 0;
  for (int j = 0; j < n_lon; ++j) {
    mesh.triangles.row(t++) << north, ring_vertex(1, j), ring_vertex(1, j + 1);
    for (int i = 1; i + 1 < n_lat; ++i) {
      mesh.triangles.row(t++) << ring_vertex(i, j), ring_vertex(i + 1, j),
          ring_vertex(i + 1, j + 1);
      mesh.triangles.row(t++) << ring_vertex(i, j), ring_vertex(i + 1, j + 1),
          ring_vertex(i, j + 1);
    }
    mesh.triangles.row(t++) << ring_vertex(n_lat - 1, j), south, ring_vertex(n_lat - 1, j + 1);
  }
  FLAPFSI_ASSERT(t == mesh.num_triangles(), "filled {} of {} triangles", t, mesh.num_triangles());
  return mesh;
}

TriangleMesh make_thin_plate_mesh(const PlanformOutline& outline, double thickness_m) {
  FLAPFSI_CHECK(std::isfinite(thickness_m) && thickness_m > 0.0, ConfigError,
                "make_thin_plate_mesh: thickness_m must be > 0 and finite, got {}; give the wing "
                "thickness in metres",
                thickness_m);
  const Index n = outline.rows();
  FLAPFSI_CHECK(n >= 3, ConfigError,
                "make_thin_plate_mesh: outline needs at least 3 points (rows x, y), got {}; give "
                "the planform polygon without repeating the first point",
                n);
  FLAPFSI_CHECK(n < std::numeric_limits<int>::max() / 2, ConfigError,
                "make_thin_plate_mesh: outline has {} points, too many for int indices; resample "
                "it",
                n);
  FLAPFSI_CHECK(outline.allFinite(), ConfigError,
                "make_thin_plate_mesh: outline points must be finite, got a NaN or infinity; "
                "check the planform data");
  std::vector<Vec2> pts(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) pts[k] = outline.row(k).transpose();
  for (Index k = 0; k < n; ++k) {
    const Index k1 = (k + 1) % n;
    FLAPFSI_CHECK(pts[k] != pts[k1], ConfigError,
                  "make_thin_plate_mesh: outline points {} and {} repeat ({}, {}); consecutive "
                  "points must differ and the last must not repeat the first, remove the "
                  "duplicate",
                  k, k1, pts[k].x(), pts[k].y());
  }
  for (Index i = 0; i < n; ++i) {
    const Vec2 &a = pts[(i + n - 1) % n], &b = pts[i], &c = pts[(i + 1) % n];
    FLAPFSI_CHECK(!(orient(a, b, c) == 0 && (a - b).dot(c - b) > 0), ConfigError,
                  "make_thin_plate_mesh: outline folds back on itself at point {} ({}, {}); the "
                  "planform must be a simple polygon, remove the spike",
                  i, b.x(), b.y());
  }
  for (Index i = 0; i < n; ++i) {
    const Vec2 &b = pts[i], &c = pts[(i + 1) % n];
    for (Index j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      FLAPFSI_CHECK(!segments_intersect(b, c, pts[j], pts[(j + 1) % n]), ConfigError,
                    "make_thin_plate_mesh: outline edges {}-{} and {}-{} intersect or touch; the "
                    "planform must be a simple (non-self-intersecting) polygon, reorder or fix "
                    "the points",
                    i, (i + 1) % n, j, (j + 1) % n);
    }
  }
  double twice_area = 0.0;
  for (Index k = 0; k < n; ++k) twice_area += cross2(pts[k], pts[(k + 1) % n]);
  const double extent = (outline.colwise().maxCoeff() - outline.colwise().minCoeff()).maxCoeff();
  FLAPFSI_CHECK(std::abs(twice_area) > 1e-12 * extent * extent, ConfigError,
                "make_thin_plate_mesh: outline encloses (almost) zero area ({} m^2 for an extent "
                "of {} m); give a planform with a non-zero area",
                0.5 * twice_area, extent);

  // Work in counter-clockwise order so that the top face is counter-clockwise from +z.
  std::vector<int> ccw(static_cast<std::size_t>(n));
  std::iota(ccw.begin(), ccw.end(), 0);
  if (twice_area < 0.0) std::reverse(ccw.begin(), ccw.end());
  const std::vector<std::array<int, 3>> cap = ear_clip(pts, ccw);

  const int m = static_cast<int>(n);
  TriangleMesh mesh;
  mesh.vertices.resize(2 * n, 3);
  for (Index k = 0; k < n; ++k) {
    mesh.vertices.row(k) << pts[k].x(), pts[k].y(), -0.5 * thickness_m;
    mesh.vertices.row(n + k) << pts[k].x(), pts[k].y(), 0.5 * thickness_m;
  }
  mesh.triangles.resize(2 * static_cast<Index>(cap.size()) + 2 * n, 3);
  Index t = 0;
  for (const auto& tri : cap) {
    mesh.triangles.row(t++) << m + tri[0], m + tri[1], m + tri[2];  // top, normal +z
    mesh.triangles.row(t++) << tri[0], tri[2], tri[1];              // bottom, normal -z
  }
  for (int k = 0; k < m; ++k) {
    const int i = ccw[k], j = ccw[(k + 1) % m];  // interior lies to the left of i -> j
    mesh.triangles.row(t++) << i, j, m + j;
    mesh.triangles.row(t++) << i, m + j, m + i;
  }
  FLAPFSI_ASSERT(t == mesh.num_triangles(), "filled {} of {} triangles", t, mesh.num_triangles());
  return mesh;
}

TriangleMesh transformed(const TriangleMesh& mesh_B, const RigidTransform& X_AB) {
  TriangleMesh mesh_A = mesh_B;
  // Row-vector form of p_A = R_AB p_B + p_AB for all vertices at once.
  mesh_A.vertices =
      (mesh_B.vertices * X_AB.rotation().transpose()).rowwise() + X_AB.translation().transpose();
  return mesh_A;
}

TriangleMesh mirrored_y(const TriangleMesh& mesh) {
  TriangleMesh out = mesh;
  out.vertices.col(1) = -mesh.vertices.col(1);
  // A reflection reverses handedness; swapping two corners turns the normals outward again.
  out.triangles.col(1) = mesh.triangles.col(2);
  out.triangles.col(2) = mesh.triangles.col(1);
  return out;
}

void write_stl(const TriangleMesh& mesh, const std::string& path, const std::string& solid_name) {
  FLAPFSI_CHECK(solid_name.find_first_of("\r\n") == std::string::npos, ConfigError,
                "write_stl: solid_name must be a single line, got '{}'; remove the line breaks",
                solid_name);
  const MeshVertices normals = mesh.face_normals();  // also checks the indices
  std::ofstream out = open_for_writing(path, "write_stl");
  out << "solid " << solid_name << '\n';
  for (Index t = 0; t < mesh.num_triangles(); ++t) {
    out << fmt::format(" facet normal {} {} {}\n  outer loop\n", normals(t, 0), normals(t, 1),
                       normals(t, 2));
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = corner(mesh, t, k);
      out << fmt::format("   vertex {} {} {}\n", p.x(), p.y(), p.z());
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid " << solid_name << '\n';
  finish_writing(out, path, "write_stl");
}

void write_obj(const TriangleMesh& mesh, const std::string& path) {
  check_indices(mesh, "write_obj");
  std::ofstream out = open_for_writing(path, "write_obj");
  out << "# flapfsi surface mesh: " << mesh.num_vertices() << " vertices, " << mesh.num_triangles()
      << " triangles (m)\n";
  for (Index v = 0; v < mesh.num_vertices(); ++v) {
    out << fmt::format("v {} {} {}\n", mesh.vertices(v, 0), mesh.vertices(v, 1),
                       mesh.vertices(v, 2));
  }
  for (Index t = 0; t < mesh.num_triangles(); ++t) {
    out << fmt::format("f {} {} {}\n", mesh.triangles(t, 0) + 1, mesh.triangles(t, 1) + 1,
                       mesh.triangles(t, 2) + 1);
  }
  finish_writing(out, path, "write_obj");
}

}  // namespace flapfsi::kinematics
