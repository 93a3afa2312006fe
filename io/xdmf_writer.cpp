// SPDX-License-Identifier: MIT
#include "io/xdmf_writer.hpp"

#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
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

/// The HDF5 file by its path relative to the XDMF file's folder.
std::string relative_h5_name(const std::string& xdmf_path, const std::string& h5_path) {
  const fs::path target(xdmf_path);
  const fs::path base = target.has_parent_path() ? target.parent_path() : fs::path(".");
  return fs::relative(fs::absolute(h5_path), fs::absolute(base)).string();
}

void write_backbones_xdmf(const std::string& xdmf_path, const std::string& h5_path,
                          const RunResult& result) {
  const std::string h5_name = relative_h5_name(xdmf_path, h5_path);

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

void write_surfaces_xdmf(const std::string& xdmf_path, const std::string& h5_path,
                         const RunResult& result) {
  const SurfaceSeries& sf = result.surfaces;
  if (sf.points.empty() || sf.nodes_per_cell <= 0)
    throw std::invalid_argument("write_surfaces_xdmf: the result has no surfaces");
  const std::string topology = sf.cell_type == "triangle6" ? "Triangle_6"
                               : sf.cell_type == "quad"    ? "Quadrilateral"
                                                           : "";
  if (topology.empty())
    throw std::invalid_argument("write_surfaces_xdmf: cell type " + sf.cell_type +
                                " (allowed: triangle6, quad)");
  const std::string h5 = relative_h5_name(xdmf_path, h5_path);
  const std::size_t n = sf.points.size(), cells = sf.cells.size() / std::size_t(sf.nodes_per_cell);
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!-- ctrfe " << result.version << ": the tubes' mid-surfaces of scene '"
    << result.scene_name << "' (" << result.fidelity
    << "), time [s]; the outer tube's nodes first (" << sf.outer_points
    << "); Warp By Vector with displacement -->\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n"
    << "    <Grid Name=\"tubes\" GridType=\"Uniform\">\n"
    << "      <Geometry GeometryType=\"XYZ\">\n"
    << "        <DataItem DataType=\"Float\" Dimensions=\"" << n
    << " 3\" Format=\"HDF\" Precision=\"8\">" << h5 << ":/surfaces/points</DataItem>\n"
    << "      </Geometry>\n"
    << "      <Topology TopologyType=\"" << topology << "\" NumberOfElements=\"" << cells << "\">\n"
    << "        <DataItem DataType=\"Int\" Dimensions=\"" << cells << " " << sf.nodes_per_cell
    << "\" Format=\"HDF\" Precision=\"8\">" << h5 << ":/surfaces/cells</DataItem>\n"
    << "      </Topology>\n"
    << "    </Grid>\n"
    << "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < sf.snapshots.size(); ++k) {
    const SurfaceSeries::Snapshot& snap = sf.snapshots[k];
    x << "      <Grid Name=\"" << snap.direction << "_alpha_m_" << snap.alpha_m_deg
      << "\" GridType=\"Uniform\">\n"
      << "        <xi:include xpointer=\"xpointer(//Grid[@Name='tubes']/*[self::Topology or "
         "self::Geometry])\"/>\n"
      << "        <Time Value=\"" << snap.time << "\"/>\n"
      << "        <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "          <DataItem DataType=\"Float\" Dimensions=\"" << n
      << " 3\" Format=\"HDF\" Precision=\"8\">" << h5 << ":/surfaces/snapshots/" << k
      << "/displacement</DataItem>\n"
      << "        </Attribute>\n"
      << "      </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_file_atomically(xdmf_path, x.str());
}

}  // namespace ctrfe
