// SPDX-License-Identifier: MIT
#include "io/xdmf_writer.hpp"

#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "io/safe_output.hpp"

namespace ctrfe {

namespace fs = std::filesystem;

namespace {

/// One polyline grid: its points come from the HDF5 dataset, the connectivity 0..m-1 inline.
/// Its time is its position along the sweep: a snap stores two backbones at the same alpha_m.
void write_grid(std::ostream& x, const std::string& h5_name, std::size_t k, std::size_t position,
                const Backbone& b) {
  const std::size_t m = b.points.size();
  x << "      <Grid Name=\"" << b.direction << "_" << position << "_alpha_m_" << b.alpha_m_deg
    << "\" GridType=\"Uniform\">\n"
    << "        <Time Value=\"" << position << "\"/>\n"
    << "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"" << m
    << "\">\n"
    << "          <DataItem Dimensions=\"1 " << m << "\" NumberType=\"Int\" Format=\"XML\">";
  for (std::size_t i = 0; i < m; ++i) x << (i ? " " : "") << i;
  x << "</DataItem>\n"
    << "        </Topology>\n"
    << "        <Geometry GeometryType=\"XYZ\">\n"
    << "          <DataItem Dimensions=\"" << m << " 3\" NumberType=\"Float\" Precision=\"8\" "
    << "Format=\"HDF\">" << h5_name << ":/backbones/" << k << "/points</DataItem>\n"
    << "        </Geometry>\n"
    << "      </Grid>\n";
}

}  // namespace

void write_backbones_xdmf(const std::string& xdmf_path, const std::string& h5_path,
                          const RunResult& result) {
  const fs::path target(xdmf_path);
  // The HDF5 file by its path relative to the XDMF file's folder.
  const fs::path base = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string h5_name = fs::relative(fs::absolute(h5_path), fs::absolute(base)).string();

  // Group the backbones by sweep direction, keeping their storage index k (the dataset name).
  std::map<std::string, std::vector<std::size_t>> by_direction;
  for (std::size_t k = 0; k < result.backbones.size(); ++k)
    by_direction[result.backbones[k].direction].push_back(k);

  std::ostringstream x;
  x.precision(10);
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!-- ctrfe " << result.version << ": backbones of scene '" << result.scene_name << "' ("
    << result.fidelity << "); time = position along the sweep, grid names give "
    << "alpha_m [deg] -->\n"
    << "<Xdmf Version=\"2.0\">\n  <Domain>\n";
  for (const auto& [direction, ks] : by_direction) {
    x << "    <Grid Name=\"" << direction
      << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t i = 0; i < ks.size(); ++i)
      write_grid(x, h5_name, ks[i], i, result.backbones[ks[i]]);
    x << "    </Grid>\n";
  }
  x << "  </Domain>\n</Xdmf>\n";
  write_file_atomically(xdmf_path, x.str());
}

}  // namespace ctrfe
