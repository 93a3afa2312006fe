// SPDX-License-Identifier: MIT
#pragma once
/// @file xdmf_writer.hpp
/// An XDMF 2 file beside a results file, so that ParaView (File > Open, "Xdmf Reader") shows the
/// stored backbone curves: one temporal collection per sweep direction, one polyline per stored
/// backbone, its "time" being the motor input alpha_m [deg]. The geometry is not copied: the XDMF
/// points at the datasets `/backbones/<k>/points` of the HDF5 file, by file name relative to the
/// XDMF file, so the two files move together.

#include <string>

#include "core/model/run_result.hpp"

namespace ctrfe {

/// Writes `xdmf_path` (atomically) describing the backbones of `result` as stored in `h5_path` by
/// write_results. Throws std::runtime_error naming the path on failure.
void write_backbones_xdmf(const std::string& xdmf_path, const std::string& h5_path,
                          const RunResult& result);

/// Writes `xdmf_path` (atomically, XDMF 3) describing the surface snapshots of `result`
/// (RunResult::surfaces, a robot's shell run) as stored in `h5_path`: the mesh of both tubes'
/// mid-surfaces once (a Uniform grid "tubes": /surfaces/points, /surfaces/cells as
/// Triangle_6 or Quadrilateral), then a temporal collection, one grid per snapshot at its time
/// [s] that includes the mesh and carries the node attribute "displacement". ParaView (Xdmf3
/// Reader) plays it as an animation with Warp By Vector; meshio's TimeSeriesReader reads it.
/// Throws std::invalid_argument when the result has no surfaces, std::runtime_error naming the
/// path when the file cannot be written.
void write_surfaces_xdmf(const std::string& xdmf_path, const std::string& h5_path,
                         const RunResult& result);

}  // namespace ctrfe
