// SPDX-License-Identifier: MIT
#include "core/model/shell_mesh_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/mesh/faceting.hpp"

namespace ctrfe {

const std::vector<ShellMeshPreset>& shell_mesh_presets() {
  static const std::vector<ShellMeshPreset> presets = {
      {"coarse", "mitc6", 8, 5.0}, {"medium", "mitc6", 12, 3.5}, {"paper", "mitc6", 17, 2.5}};
  return presets;
}

const ShellMeshPreset* find_shell_mesh_preset(const std::string& name) {
  for (const ShellMeshPreset& p : shell_mesh_presets())
    if (name == p.name) return &p;
  return nullptr;
}

namespace {

mesh::ElementType element_type(const std::string& element) {
  return element == "mitc6" ? mesh::ElementType::tri6 : mesh::ElementType::quad4;
}

}  // namespace

mesh::TubeMeshSpec tube_mesh_spec(const Tube& tube, const ShellOptions& o) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = 0.5 * (tube.outer_diameter - tube.wall);
  spec.thickness = tube.wall;
  spec.segments = tube.segments;
  spec.n_circ = o.n_circ;
  for (const Segment& seg : tube.segments)
    spec.n_axial.push_back(std::max(1, int(std::ceil(seg.length / o.element_length - 1e-9))));
  spec.type = element_type(o.element);
  return spec;
}

ShellMeshPlan plan_shell_mesh(const Scene& scene) {
  ShellMeshPlan plan;
  const ShellOptions& o = scene.shell;
  const mesh::ElementType type = element_type(o.element);
  for (const Tube& t : scene.tubes) {
    const mesh::TubeMeshSpec spec = tube_mesh_spec(t, o);
    long along = 0;
    for (const int k : spec.n_axial) along += k;
    TubeMeshCounts c;
    c.tube = t.name;
    // The numbering of tube_mesh.hpp: quad4 rings x around; tri6 2K + 1 stations x 2 n around.
    c.elements = type == mesh::ElementType::quad4 ? o.n_circ * along : 2L * o.n_circ * along;
    c.nodes =
        type == mesh::ElementType::quad4 ? o.n_circ * (along + 1) : 2L * o.n_circ * (2 * along + 1);
    plan.elements += c.elements;
    plan.nodes += c.nodes;
    plan.tubes.push_back(c);
  }
  plan.dofs = 5 * plan.nodes;
  for (std::size_t k = 0; k + 1 < scene.tubes.size(); ++k) {
    const Tube &outer = scene.tubes[k], &inner = scene.tubes[k + 1];
    TubeInterface i;
    i.outer = outer.name;
    i.inner = inner.name;
    i.clearance = 0.5 * (outer.inner_diameter() - inner.outer_diameter);
    i.bore_sag = mesh::faceting_deviation(type, o.n_circ, 0.5 * outer.inner_diameter()).inward;
    plan.interfaces.push_back(i);
  }
  return plan;
}

int resolving_n_circ(const std::string& element, double rho, double clearance) {
  if (!(clearance > 0.0)) throw std::invalid_argument("resolving_n_circ: clearance must be > 0");
  const mesh::ElementType type = element_type(element);
  for (int n = 3; n < 4096; ++n)
    if (mesh::faceting_deviation(type, n, rho).inward <= kSagPerClearance * clearance) return n;
  return 4096;
}

}  // namespace ctrfe
