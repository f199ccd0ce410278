// Closed triangulated surfaces of the insect's parts (ellipsoidal body, thin-plate wings) for
// geometry checks, mass properties and export to ParaView (STL) or other tools (OBJ).
#pragma once

#include "flapfsi/core/transform.hpp"
#include "flapfsi/core/types.hpp"

#include <string>

namespace flapfsi::kinematics {

/// Points in 3-D, one per row (row-major so numpy arrays map without a copy).
using MeshVertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Vertex indices of each triangle, one triangle per row.
using MeshTriangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// A planform polygon in the x-y plane, one point per row.
using PlanformOutline = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// A closed triangulated surface in a part's own frame (metres).
///
/// The queries below throw DimensionError when a triangle refers to a vertex that does not
/// exist, because a silently wrong volume or area is worse than a stop.
struct TriangleMesh {
  MeshVertices vertices;    ///< one row per vertex, m
  MeshTriangles triangles;  ///< vertex indices, counter-clockwise seen from outside

  Index num_vertices() const { return vertices.rows(); }
  Index num_triangles() const { return triangles.rows(); }

  /// Unit outward normal of each triangle (rows); a zero row for a degenerate triangle.
  MeshVertices face_normals() const;
  /// Area of each triangle, m^2.
  Eigen::VectorXd face_areas() const;
  /// Total surface area, m^2.
  double area() const;
  /// Signed enclosed volume by the divergence theorem (m^3); positive when normals point
  /// outward. Independent of the origin only for a closed surface.
  double signed_volume() const;
  /// Area-weighted centroid of the surface (not of the enclosed solid); throws NumericalError
  /// for a mesh of zero area.
  Vec3 centroid_of_area() const;
  /// True when every edge is shared by exactly two triangles with opposite orientation
  /// (and every index is valid and no triangle repeats a vertex).
  bool is_closed_and_consistently_oriented() const;
};

/// Ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 centred at the origin; the body's long axis is x,
/// so the poles lie on the x axis. Latitude/longitude mesh: n_lat >= 3 latitude bands of equal
/// polar angle from pole to pole (the two polar bands are triangle fans, the n_lat - 2 bands
/// between them rings of quads split into two triangles) and n_lon >= 3 equal segments around
/// the x axis. The vertices lie on the surface, so the enclosed volume is slightly less than
/// 4/3 pi a b c, with an error of second order in the mesh spacing.
TriangleMesh make_ellipsoid_mesh(double a_m, double b_m, double c_m, int n_lat, int n_lon);

/// Thin plate of the given thickness: the planform is a simple polygon in the x-y plane
/// (x chordwise, y spanwise; points as rows, either orientation accepted, not closed, i.e.
/// last != first), extruded to z = +-thickness/2. Top and bottom faces are triangulated by ear
/// clipping of the polygon; the side wall has 2 triangles per polygon edge. Vertex k of the
/// outline becomes vertex k (bottom, z < 0) and vertex n + k (top) of the mesh.
TriangleMesh make_thin_plate_mesh(const PlanformOutline& outline, double thickness_m);

/// Applies a rigid transform to every vertex (mirroring is NOT a rigid transform; see
/// mirrored_y()): given the mesh in frame B, returns it in frame A.
TriangleMesh transformed(const TriangleMesh& mesh_B, const RigidTransform& X_AB);

/// Mirror image through the x-z plane (y -> -y) with the triangle orientation flipped so the
/// normals stay outward (used for the right wing from the left one).
TriangleMesh mirrored_y(const TriangleMesh& mesh);

/// Writes an ASCII STL (for ParaView); throws flapfsi::Error naming the path if the file cannot
/// be opened or written. `solid_name` must be a single line.
void write_stl(const TriangleMesh& mesh, const std::string& path, const std::string& solid_name);
/// Writes a Wavefront OBJ (1-based indices); throws flapfsi::Error naming the path if the file
/// cannot be opened or written.
void write_obj(const TriangleMesh& mesh, const std::string& path);

}  // namespace flapfsi::kinematics
