// SPDX-License-Identifier: MIT
#include "contact/contact_surface.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/exec/parallel.hpp"

namespace ctrfe::contact {

ContactSurface::ContactSurface(const mesh::ShellMesh& mesh, SurfaceSide side)
    : type_(mesh.type),
      side_(side),
      conn_(mesh.connectivity),
      thickness_(mesh.thickness),
      conn_host_(exec::create_mirror_view(conn_)),
      thickness_host_(exec::create_mirror_view(thickness_)) {
  if (mesh.nodes() == 0 || mesh.elements() == 0)
    throw std::invalid_argument("ContactSurface: empty mesh");
  exec::deep_copy(conn_host_, conn_);
  exec::deep_copy(thickness_host_, thickness_);
  if (conn_.extent(1) != static_cast<std::size_t>(nodes_per_face()))
    throw std::invalid_argument("ContactSurface: connectivity has " +
                                std::to_string(conn_.extent(1)) + " nodes per element, the type " +
                                std::to_string(nodes_per_face()));
  for (std::size_t a = 0; a < thickness_host_.extent(0); ++a)
    if (!(thickness_host_(a) > 0.0))
      throw std::invalid_argument("ContactSurface: thickness of node " + std::to_string(a) +
                                  " is not > 0");
  // Free edges: corner edges used by one face (the tube's end rings). Keyed by the sorted corner
  // pair; a tri6 edge is identified by its corners (its mid-side node is shared with them).
  std::map<std::pair<int, int>, int> uses;
  auto key = [&](std::size_t f, int e) {
    const FaceEdge E = face_edge(type_, e);
    const int p = face_node(f, E.corner0), q = face_node(f, E.corner1);
    return std::make_pair(std::min(p, q), std::max(p, q));
  };
  for (std::size_t f = 0; f < faces(); ++f)
    for (int e = 0; e < face_edges(type_); ++e) ++uses[key(f, e)];
  free_edge_ = exec::View<char*>("contact::free_edges", 4 * faces());
  free_edge_host_ = exec::create_mirror_view(free_edge_);
  for (std::size_t f = 0; f < faces(); ++f)
    for (int e = 0; e < face_edges(type_); ++e)
      free_edge_host_(4 * f + static_cast<std::size_t>(e)) = uses[key(f, e)] == 1;
  exec::deep_copy(free_edge_, free_edge_host_);
  y_ = exec::View<double**>("contact::surface_points", mesh.nodes(), 3);
  y_host_ = exec::create_mirror_view(y_);
  normal_ = exec::View<double**>("contact::surface_normals", mesh.nodes(), 3);
  normal_host_ = exec::create_mirror_view(normal_);
  update(mesh.x, mesh.director);
  compute_tributary_areas();
}

void ContactSurface::compute_tributary_areas() {
  using Vec3 = Eigen::Vector3d;
  area_.assign(nodes(), 0.0);
  const auto y = [this](std::size_t f, int a) { return point(std::size_t(face_node(f, a))); };
  for (std::size_t f = 0; f < faces(); ++f) {
    if (type_ == mesh::ElementType::quad4) {
      // |dy/dxi x dy/deta| N_a at the 2 x 2 Gauss points of [-1, 1]^2 (weights 1).
      const double g = 1.0 / std::sqrt(3.0);
      for (const double xi : {-g, g})
        for (const double eta : {-g, g}) {
          const double sa[4] = {-1, 1, 1, -1}, ta[4] = {-1, -1, 1, 1};
          Vec3 dxi = Vec3::Zero(), deta = Vec3::Zero();
          for (int a = 0; a < 4; ++a) {
            dxi += 0.25 * sa[a] * (1 + ta[a] * eta) * y(f, a);
            deta += 0.25 * ta[a] * (1 + sa[a] * xi) * y(f, a);
          }
          const double jac = dxi.cross(deta).norm();
          for (int a = 0; a < 4; ++a)
            area_[std::size_t(face_node(f, a))] +=
                jac * 0.25 * (1 + sa[a] * xi) * (1 + ta[a] * eta);
        }
    } else {
      // Corners 0, 1, 2, mid-sides 3 (0-1), 4 (1-2), 5 (2-0): three corner triangles and the
      // middle one.
      constexpr int sub[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
      for (const auto& t : sub) {
        const double a = 0.5 * (y(f, t[1]) - y(f, t[0])).cross(y(f, t[2]) - y(f, t[0])).norm();
        for (const int k : t) area_[std::size_t(face_node(f, k))] += a / 3.0;
      }
    }
  }
  total_area_ = 0.0;
  for (const double a : area_) total_area_ += a;
}

void ContactSurface::update(const exec::View<const double**>& x,
                            const exec::View<const double**>& V) {
  if (x.extent(0) != nodes() || V.extent(0) != nodes() || x.extent(1) != 3 || V.extent(1) != 3)
    throw std::invalid_argument("ContactSurface::update: x and V must be (" +
                                std::to_string(nodes()) + ", 3)");
  // y_a = x_a + sigma (t_a / 2) V_a, n_a = sigma V_a: 4 flops per component, 72 bytes read and
  // 48 written per node.
  const exec::View<double**> y = y_, n = normal_;
  const exec::View<double*> t = thickness_;
  const double sigma = sign();
  exec::parallel_for(
      "contact::surface_points", nodes(), CTRFE_LAMBDA(x, V, y, n, t, sigma)(std::size_t a) {
        const double h = 0.5 * sigma * t(a);
        for (std::size_t d = 0; d < 3; ++d) {
          y(a, d) = x(a, d) + h * V(a, d);
          n(a, d) = sigma * V(a, d);
        }
      });
  exec::deep_copy(y_host_, y_);  // for the broad phase and the host's readers
  exec::deep_copy(normal_host_, normal_);
}

TubePairSurfaces::TubePairSurfaces(const mesh::ShellMesh& outer_tube,
                                   const mesh::ShellMesh& inner_tube, bool symmetric_roles)
    : outer_bore(outer_tube, SurfaceSide::inner),
      inner_outside(inner_tube, SurfaceSide::outer),
      symmetric(symmetric_roles) {}

std::vector<ContactRole> TubePairSurfaces::roles() const {
  std::vector<ContactRole> r{{&inner_outside, &outer_bore}};
  if (symmetric) r.push_back({&outer_bore, &inner_outside});
  return r;
}

}  // namespace ctrfe::contact
