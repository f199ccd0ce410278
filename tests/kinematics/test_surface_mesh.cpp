// Surface meshes: convergence of the ellipsoid, exact thin-plate integrals, mirroring,
// transforms, input checks and STL/OBJ export.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/kinematics/surface_mesh.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

using namespace flapfsi;
using namespace flapfsi::kinematics;

namespace {

double shoelace_area(const PlanformOutline& p) {
  double twice = 0.0;
  for (Index k = 0; k < p.rows(); ++k) {
    const Index j = (k + 1) % p.rows();
    twice += p(k, 0) * p(j, 1) - p(j, 0) * p(k, 1);
  }
  return 0.5 * std::abs(twice);
}

double perimeter(const PlanformOutline& p) {
  double len = 0.0;
  for (Index k = 0; k < p.rows(); ++k) len += (p.row((k + 1) % p.rows()) - p.row(k)).norm();
  return len;
}

PlanformOutline reversed(const PlanformOutline& p) {
  return p.colwise().reverse();
}

/// Left-wing-like planform (mm -> m) with a trailing-edge notch, so it is not convex.
PlanformOutline notched_wing() {
  PlanformOutline p(12, 2);
  p << 1.0, 0.0, 1.5, 2.0, 1.8, 5.0, 1.6, 8.0, 1.0, 10.0, 0.0, 10.5,  //
      -1.2, 9.5, -1.8, 7.0, -0.8, 6.0, -1.9, 5.0, -2.2, 2.0, -2.0, 0.0;
  return 1e-3 * p;
}

/// L shape with a vertex in the middle of one edge (collinear with its neighbours).
PlanformOutline l_shape() {
  PlanformOutline p(7, 2);
  p << 0.0, 0.0, 0.02, 0.0, 0.02, 0.01, 0.01, 0.01, 0.01, 0.02, 0.0, 0.02, 0.0, 0.01;
  return p;
}

PlanformOutline convex_pentagon() {
  PlanformOutline p(5, 2);
  p << 0.0, 0.0, 0.03, -0.002, 0.04, 0.015, 0.02, 0.03, -0.005, 0.018;
  return p;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

int count_lines_starting_with(const std::string& path, const std::string& prefix) {
  std::ifstream in(path);
  int count = 0;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, prefix.size(), prefix) == 0) ++count;
  }
  return count;
}

}  // namespace

TEST_CASE("ellipsoid mesh is closed, outward and has the expected counts") {
  const double a = 4e-3, b = 1e-3, c = 1.2e-3;
  const TriangleMesh mesh = make_ellipsoid_mesh(a, b, c, 6, 8);
  REQUIRE(mesh.num_vertices() == 2 + 5 * 8);
  REQUIRE(mesh.num_triangles() == 2 * 8 * 5);
  REQUIRE(mesh.is_closed_and_consistently_oriented());
  REQUIRE(mesh.signed_volume() > 0.0);
  REQUIRE(mesh.vertices.col(0).maxCoeff() == Approx(a));
  REQUIRE(mesh.vertices.col(0).minCoeff() == Approx(-a));
  REQUIRE(mesh.centroid_of_area().norm() < 1e-15);

  const TriangleMesh fine = make_ellipsoid_mesh(a, b, c, 12, 16);
  const MeshVertices normals = fine.face_normals();
  for (Index t = 0; t < fine.num_triangles(); ++t) {
    const Vec3 centre =
        (fine.vertices.row(fine.triangles(t, 0)) + fine.vertices.row(fine.triangles(t, 1)) +
         fine.vertices.row(fine.triangles(t, 2)))
            .transpose() /
        3.0;
    REQUIRE(normals.row(t).norm() == Approx(1.0));
    REQUIRE(normals.row(t).dot(centre) > 0.0);
  }
}

TEST_CASE("ellipsoid volume and sphere area converge at second order") {
  const double a = 4e-3, b = 1e-3, c = 1.2e-3, r = 2e-3;
  const double exact_volume = 4.0 / 3.0 * pi * a * b * c;
  const double exact_area = 4.0 * pi * r * r;
  double volume_error[3], area_error[3];
  for (int level = 0; level < 3; ++level) {
    const int n_lat = 16 << level, n_lon = 32 << level;
    volume_error[level] =
        std::abs(make_ellipsoid_mesh(a, b, c, n_lat, n_lon).signed_volume() - exact_volume);
    area_error[level] = std::abs(make_ellipsoid_mesh(r, r, r, n_lat, n_lon).area() - exact_area);
  }
  for (int level = 0; level < 2; ++level) {
    const double volume_order = std::log2(volume_error[level] / volume_error[level + 1]);
    const double area_order = std::log2(area_error[level] / area_error[level + 1]);
    INFO("level " << level << ": volume order " << volume_order << ", area order " << area_order);
    REQUIRE(volume_order == Approx(2.0).margin(0.3));
    REQUIRE(area_order == Approx(2.0).margin(0.3));
  }
  REQUIRE(volume_error[2] < 2e-3 * exact_volume);
}

TEST_CASE("thin plate integrals are exact for convex and non-convex planforms") {
  const double thickness = 1e-4;
  for (const PlanformOutline& outline : {convex_pentagon(), notched_wing(), l_shape()}) {
    const double area = shoelace_area(outline);
    const double expected_surface = 2.0 * area + perimeter(outline) * thickness;
    for (const PlanformOutline& oriented : {outline, reversed(outline)}) {
      const TriangleMesh mesh = make_thin_plate_mesh(oriented, thickness);
      REQUIRE(mesh.num_vertices() == 2 * outline.rows());
      REQUIRE(mesh.num_triangles() == 2 * (outline.rows() - 2) + 2 * outline.rows());
      REQUIRE(mesh.is_closed_and_consistently_oriented());
      REQUIRE(mesh.signed_volume() > 0.0);
      REQUIRE(mesh.signed_volume() == Approx(area * thickness).epsilon(1e-12));
      REQUIRE(mesh.area() == Approx(expected_surface).epsilon(1e-12));
      REQUIRE(mesh.face_areas().minCoeff() > 0.0);  // no zero-area ears
      REQUIRE(mesh.vertices(outline.rows(), 2) == Approx(0.5 * thickness));
      REQUIRE(mesh.vertices(0, 2) == Approx(-0.5 * thickness));
    }
  }
}

TEST_CASE("the orientation check notices open and inconsistently oriented meshes") {
  TriangleMesh mesh = make_ellipsoid_mesh(1.0, 1.0, 1.0, 4, 5);
  REQUIRE(mesh.is_closed_and_consistently_oriented());
  TriangleMesh flipped = mesh;
  flipped.triangles.row(3) = mesh.triangles.row(3).reverse();
  REQUIRE_FALSE(flipped.is_closed_and_consistently_oriented());
  TriangleMesh open = mesh;
  open.triangles.conservativeResize(mesh.num_triangles() - 1, 3);
  REQUIRE_FALSE(open.is_closed_and_consistently_oriented());
  REQUIRE_FALSE(TriangleMesh{}.is_closed_and_consistently_oriented());

  TriangleMesh broken = mesh;
  broken.triangles(0, 1) = static_cast<int>(mesh.num_vertices());
  REQUIRE_FALSE(broken.is_closed_and_consistently_oriented());
  REQUIRE_THROWS_AS(broken.signed_volume(), DimensionError);
  REQUIRE_THROWS_WITH(broken.face_areas(), flapfsi_test::contains("triangle indices"));
  REQUIRE_THROWS_AS(TriangleMesh{}.centroid_of_area(), NumericalError);
}

TEST_CASE("mirrored_y gives the right wing from the left one") {
  const TriangleMesh left = make_thin_plate_mesh(notched_wing(), 1e-4);
  const TriangleMesh right = mirrored_y(left);
  REQUIRE(right.is_closed_and_consistently_oriented());
  REQUIRE(right.signed_volume() == Approx(left.signed_volume()).epsilon(1e-14));
  REQUIRE(right.area() == Approx(left.area()).epsilon(1e-14));
  REQUIRE(right.vertices.col(1) == -left.vertices.col(1));
  REQUIRE(right.vertices.col(0) == left.vertices.col(0));
  REQUIRE(right.vertices.col(2) == left.vertices.col(2));
  REQUIRE(right.vertices.col(1).maxCoeff() <= 0.0);
  const Vec3 c_left = left.centroid_of_area(), c_right = right.centroid_of_area();
  REQUIRE(c_right.y() == Approx(-c_left.y()));
  REQUIRE(mirrored_y(right).triangles == left.triangles);
}

TEST_CASE("transformed() moves the mesh rigidly") {
  const TriangleMesh mesh_B = make_thin_plate_mesh(notched_wing(), 1e-4);
  const RigidTransform X_AB(rotation_from_euler({0.4, -0.3, 1.1}), Vec3(0.01, -0.004, 0.002));
  const TriangleMesh mesh_A = transformed(mesh_B, X_AB);
  REQUIRE(mesh_A.is_closed_and_consistently_oriented());
  REQUIRE(mesh_A.signed_volume() == Approx(mesh_B.signed_volume()).epsilon(1e-10));
  REQUIRE(mesh_A.area() == Approx(mesh_B.area()).epsilon(1e-12));
  const Vec3 expected = X_AB.transform_point(mesh_B.centroid_of_area());
  REQUIRE((mesh_A.centroid_of_area() - expected).norm() < 1e-15);
  const Vec3 v7_B = mesh_B.vertices.row(7).transpose();
  REQUIRE((mesh_A.vertices.row(7).transpose() - X_AB.transform_point(v7_B)).norm() < 1e-16);
}

TEST_CASE("bad builder input throws ConfigError naming the parameter") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_AS(make_ellipsoid_mesh(-1e-3, 1e-3, 1e-3, 8, 8), ConfigError);
  REQUIRE_THROWS_WITH(make_ellipsoid_mesh(-1e-3, 1e-3, 1e-3, 8, 8),
                      flapfsi_test::contains("a_m must be > 0"));
  REQUIRE_THROWS_WITH(make_ellipsoid_mesh(1e-3, nan, 1e-3, 8, 8), flapfsi_test::contains("b_m"));
  REQUIRE_THROWS_WITH(make_ellipsoid_mesh(1e-3, 1e-3, 0.0, 8, 8), flapfsi_test::contains("c_m"));
  REQUIRE_THROWS_AS(make_ellipsoid_mesh(1e-3, 1e-3, 1e-3, 2, 8), ConfigError);
  REQUIRE_THROWS_WITH(make_ellipsoid_mesh(1e-3, 1e-3, 1e-3, 2, 8),
                      flapfsi_test::contains("n_lat must be >= 3"));
  REQUIRE_THROWS_WITH(
      make_ellipsoid_mesh(1e-3, 1e-3, 1e-3, 8, 2),
      flapfsi_test::contains("n_lon must be >= 3 segments around the x axis, got 2"));

  const PlanformOutline square = (PlanformOutline(4, 2) << 0, 0, 1, 0, 1, 1, 0, 1).finished();
  REQUIRE_THROWS_AS(make_thin_plate_mesh(square, -0.001), ConfigError);
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(square, -0.001),
                      flapfsi_test::contains("thickness_m must be > 0 and finite, got -0.001"));
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(square, std::numeric_limits<double>::infinity()),
                      flapfsi_test::contains("thickness_m"));
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(square.topRows(2), 1e-4),
                      flapfsi_test::contains("outline needs at least 3 points"));

  PlanformOutline bad = square;
  bad(2, 0) = nan;
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(bad, 1e-4), flapfsi_test::contains("finite"));
  const PlanformOutline bowtie = (PlanformOutline(4, 2) << 0, 0, 1, 1, 1, 0, 0, 1).finished();
  REQUIRE_THROWS_AS(make_thin_plate_mesh(bowtie, 1e-4), ConfigError);
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(bowtie, 1e-4), flapfsi_test::contains("intersect"));
  const PlanformOutline repeated =
      (PlanformOutline(5, 2) << 0, 0, 1, 0, 1, 0, 1, 1, 0, 1).finished();
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(repeated, 1e-4), flapfsi_test::contains("repeat"));
  const PlanformOutline closed = (PlanformOutline(5, 2) << 0, 0, 1, 0, 1, 1, 0, 1, 0, 0).finished();
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(closed, 1e-4),
                      flapfsi_test::contains("must not repeat the first"));
  const PlanformOutline spike =
      (PlanformOutline(5, 2) << 0, 0, 1, 0, 1, 1, 1, 2, 1, 1.5).finished();
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(spike, 1e-4), flapfsi_test::contains("folds back"));
  const PlanformOutline sliver = (PlanformOutline(3, 2) << 0, 0, 1, 0, 0.5, 1e-20).finished();
  REQUIRE_THROWS_AS(make_thin_plate_mesh(sliver, 1e-4), ConfigError);
  REQUIRE_THROWS_WITH(make_thin_plate_mesh(sliver, 1e-4), flapfsi_test::contains("zero area"));
}

TEST_CASE("STL and OBJ files hold every facet and vertex") {
  const TriangleMesh mesh = make_ellipsoid_mesh(4e-3, 1e-3, 1.2e-3, 5, 7);
  const std::string stl = temp_path("flapfsi_test_surface_mesh.stl");
  const std::string obj = temp_path("flapfsi_test_surface_mesh.obj");
  write_stl(mesh, stl, "body");
  write_obj(mesh, obj);
  REQUIRE(count_lines_starting_with(stl, "solid body") == 1);
  REQUIRE(count_lines_starting_with(stl, "facet normal") == mesh.num_triangles());
  REQUIRE(count_lines_starting_with(stl, "vertex ") == 3 * mesh.num_triangles());
  REQUIRE(count_lines_starting_with(stl, "endsolid body") == 1);
  REQUIRE(count_lines_starting_with(obj, "v ") == mesh.num_vertices());
  REQUIRE(count_lines_starting_with(obj, "f ") == mesh.num_triangles());

  // Reading the OBJ back must give the same solid, so the indices are 1-based and the
  // numbers are written without loss.
  TriangleMesh reread;
  reread.vertices.resize(mesh.num_vertices(), 3);
  reread.triangles.resize(mesh.num_triangles(), 3);
  std::ifstream in(obj);
  Index nv = 0, nt = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      fields >> reread.vertices(nv, 0) >> reread.vertices(nv, 1) >> reread.vertices(nv, 2);
      ++nv;
    } else if (tag == "f") {
      int i = 0, j = 0, k = 0;
      fields >> i >> j >> k;
      reread.triangles.row(nt++) << i - 1, j - 1, k - 1;
    }
  }
  REQUIRE(reread.vertices == mesh.vertices);
  REQUIRE(reread.triangles == mesh.triangles);
  std::filesystem::remove(stl);
  std::filesystem::remove(obj);

  const std::string unwritable = "/nonexistent-flapfsi-dir/mesh.stl";
  REQUIRE_THROWS_AS(write_stl(mesh, unwritable, "body"), Error);
  REQUIRE_THROWS_WITH(write_stl(mesh, unwritable, "body"), flapfsi_test::contains(unwritable));
  REQUIRE_THROWS_WITH(write_obj(mesh, "/nonexistent-flapfsi-dir/mesh.obj"),
                      flapfsi_test::contains("/nonexistent-flapfsi-dir/mesh.obj"));
  REQUIRE_THROWS_AS(write_stl(mesh, stl, "two\nlines"), ConfigError);
}
