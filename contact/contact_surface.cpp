// SPDX-License-Identifier: MIT
#include "contact/contact_surface.hpp"

#include <algorithm>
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
  update(mesh.x, mesh.director);
}

void ContactSurface::update(const exec::View<const double**>& x,
                            const exec::View<const double**>& V) {
  if (x.extent(0) != nodes() || V.extent(0) != nodes() || x.extent(1) != 3 || V.extent(1) != 3)
    throw std::invalid_argument("ContactSurface::update: x and V must be (" +
                                std::to_string(nodes()) + ", 3)");
  // y_a = x_a + sigma (t_a / 2) V_a: 3 flops per component, 72 bytes read per node.
  const exec::View<double**> y = y_;
  const exec::View<double*> t = thickness_;
  const double half_sign = 0.5 * sign();
  exec::parallel_for(
      "contact::surface_points", nodes(), CTRFE_LAMBDA(x, V, y, t, half_sign)(std::size_t a) {
        const double h = half_sign * t(a);
        for (std::size_t d = 0; d < 3; ++d) y(a, d) = x(a, d) + h * V(a, d);
      });
  exec::deep_copy(y_host_, y_);  // for the broad phase and the host's readers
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
