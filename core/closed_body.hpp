#pragma once
// Closed (bluff) surfaces: sphere generators, the closed-mesh check, and the surface velocity and
// pressure of a vortex-ring lattice on a closed body (thesis §4.4, §5.1).
//
// A closed surface has no wake. Its panels' normals point out of the body (docs/cli.md panel
// order), so a ring's circulation G is positive by the right-hand rule about the outward normal.
// The ring lattice is a constant-doublet sheet: with the interior at rest, the exterior surface
// potential is Φ = −G + const, so the ring circulations are unique only up to that constant
// (thesis §4.4) and the exterior tangential velocity is −∇G.
#include <string>

#include "core/options.hpp"
#include "core/surface.hpp"

namespace fastwake {

enum class SphereMesh { LatLong, CubeSphere };

/// A sphere of `radius` about `center`. LatLong: `latitude_panels` bands of equal polar angle
/// from the +z pole to the −z pole, `longitude_panels` panels per band, the bands at the poles
/// triangles (a triangle repeats its last node); longitude_panels·latitude_panels panels.
/// CubeSphere: each face of the cube split into `cube_divisions`² quadrilaterals of equal angle
/// (equiangular gnomonic projection); 6·cube_divisions² panels.
struct SphereParams {
  double radius = 1.0;
  Vec3 center = Vec3::Zero();
  SphereMesh mesh = SphereMesh::LatLong;
  int latitude_panels = 32;
  int longitude_panels = 64;
  int cube_divisions = 18;
  int num_panels() const {
    return mesh == SphereMesh::LatLong ? latitude_panels * longitude_panels : 6 * cube_divisions * cube_divisions;
  }
};

/// A closed, non-lifting Surface with outward normals.
Surface make_sphere(const SphereParams& p, std::string name, std::string group);

enum class BodyEnd { Elliptic, Ogive, Cone };

template <>
struct EnumNames<SphereMesh> {
  static constexpr std::array<std::pair<SphereMesh, std::string_view>, 2> table{
      {{SphereMesh::LatLong, "lat-long"}, {SphereMesh::CubeSphere, "cube-sphere"}}};
};
template <>
struct EnumNames<BodyEnd> {
  static constexpr std::array<std::pair<BodyEnd, std::string_view>, 3> table{
      {{BodyEnd::Elliptic, "elliptic"}, {BodyEnd::Ogive, "ogive"}, {BodyEnd::Cone, "cone"}}};
};

/// A body of revolution along +x (optionally with elliptical cross-sections): the nose tip at
/// `origin`, the tail tip at origin + length·x̂. Radius r(x): the nose over its first
/// nose_length, a cylinder of radius ½·max_diameter, the tail over the last tail_length, each
/// end elliptic (r = R√(1 − (1 − t)²)), tangent ogive or conical (t: 0 at the tip, 1 where the
/// end meets the cylinder). Cross-sections: y semi-axis r, z semi-axis height_ratio·r.
/// `axial_panels` from tip to tip (cosine-spaced: clustered at both tips), `circumferential_panels`
/// around; the panels at the tips are triangles.
struct FuselageParams {
  double length = 4.0;
  double max_diameter = 0.5;
  double nose_length = 1.0;
  double tail_length = 1.5;
  BodyEnd nose = BodyEnd::Elliptic;
  BodyEnd tail = BodyEnd::Ogive;
  double height_ratio = 1.0;
  int axial_panels = 40;
  int circumferential_panels = 24;
  Vec3 origin = Vec3::Zero();
  int num_panels() const { return axial_panels * circumferential_panels; }
  std::string validate() const;  ///< empty when valid
};

Surface make_fuselage(const FuselageParams& p, std::string name, std::string group);

/// A closed, non-lifting Surface from an imported mesh (reference chord: the bounding-box size).
Surface make_closed_surface(Mesh mesh, std::string name, std::string group);

/// Measured properties of a supposedly closed mesh.
struct ClosedMeshCheck {
  int free_edges = 0;          ///< edges with one panel only (holes)
  int misoriented_edges = 0;   ///< edges walked the same way by both panels (inconsistent normals)
  int nonmanifold_edges = 0;   ///< edges shared by more than two panels
  Vec3 area_vector = Vec3::Zero();  ///< Σ ½ d1×d2: zero for a closed, consistently oriented mesh
  double total_area = 0;       ///< Σ |½ d1×d2|
  double volume = 0;           ///< enclosed volume by the divergence theorem: positive when normals point out
  /// Empty when the mesh is a valid closed surface with outward normals, else what is wrong.
  std::string problem() const;
};

ClosedMeshCheck check_closed_mesh(const Mesh& m);

/// Surface velocity (relative to the surface, tangential) and pressure of one closed surface.
struct ClosedSurfaceFlow {
  Points velocity;        ///< 3×P exterior surface velocity
  Eigen::VectorXd cp;     ///< Cp = (|V∞ − V_cp|² − |V_s|²) / V_ref², steady Bernoulli
};

/// Least-squares gradient in each panel's tangent plane of a per-ring field f, fitted to the
/// differences to the edge neighbours (weights 1/distance²); exact for linear fields on any
/// mesh, unlike the Green–Gauss form of the lifting-surface loads, which is inconsistent on the
/// skewed panels at a cube sphere's cube edges (measured: first order there, not better).
Points surface_gradient(const Lattice& L, const Eigen::VectorXd& f);

/// Exterior surface flow of a closed lattice with ring circulations G (lattice order):
///   V_s = P_t(V_rel) + ½ ΔV,   ΔV = V_out − V_in = −∇G,
/// the tangential part of the mean relative velocity at the control points (free stream + every
/// induced velocity − surface velocity: `relative_velocity`, 3×P) plus half the sheet's jump, and
/// steady-Bernoulli Cp with the relative onset flow `onset` (3×P: V∞ − V_cp). ∂Φ/∂t is left out
/// (see closed_body.cpp).
ClosedSurfaceFlow closed_surface_flow(const Lattice& L, const Eigen::VectorXd& G, const Points& relative_velocity,
                                      const Points& onset, double v_ref);

}  // namespace fastwake
