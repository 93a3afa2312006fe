// SPDX-License-Identifier: MIT
#include "apps/drivers/section_frame.hpp"

#include <Eigen/Geometry>

namespace ctrfe::drivers {

Eigen::Matrix3d section_frame(const kernels::ShellSystem& s, const std::vector<int>& ring,
                              int marker, bool reference) {
  using Vec3 = Eigen::Vector3d;
  auto at = [&](int n) {
    return reference ? s.reference_position(std::size_t(n)) : s.position(std::size_t(n));
  };
  Vec3 c = Vec3::Zero();
  for (int n : ring) c += at(n);
  c /= double(ring.size());
  Vec3 normal = Vec3::Zero();
  for (std::size_t j = 0; j < ring.size(); ++j)
    normal += (at(ring[j]) - c).cross(at(ring[(j + 1) % ring.size()]) - c);
  // Any fixed orientation rule serves: the same one gives the reference and the current frame.
  const Vec3 t = normal.normalized();
  Vec3 n = at(marker) - c;
  n = (n - n.dot(t) * t).normalized();
  Eigen::Matrix3d f;
  f << t, n, t.cross(n);
  return f;
}

Eigen::Vector3d ring_centre(const kernels::ShellSystem& shell, const kernels::TubeRings& rings,
                            std::size_t ring) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < rings.nodes_per_ring; ++j)
    c += shell.position(ring * rings.nodes_per_ring + j);
  return c / double(rings.nodes_per_ring);
}

std::vector<std::array<double, 3>> ring_centres(const kernels::ShellSystem& shell,
                                                const kernels::TubeRings& rings) {
  std::vector<std::array<double, 3>> points;
  points.reserve(rings.rings);
  for (std::size_t k = 0; k < rings.rings; ++k) {
    const Eigen::Vector3d c = ring_centre(shell, rings, k);
    points.push_back({c.x(), c.y(), c.z()});
  }
  return points;
}

}  // namespace ctrfe::drivers
