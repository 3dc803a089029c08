// XDMF sidecars: a small XML file next to an HDF5 result that tells ParaView (and VisIt) how to
// read its arrays as a mesh with fields. The data stay in the HDF5 file.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace segflow::io {

// A time series of cell fields on a structured x-z grid of nx x nz cells. Node coordinates are the
// dataset `nodes` ([(nx+1)(nz+1)][2], z fastest, each (x, z)); each field is a dataset
// `<path>` of shape [T][nx][nz] (time-dependent) or [nx][nz] (static, listed in static_fields).
struct XdmfGrid {
  std::string h5_file;  // file name relative to the .xdmf
  int nx = 1, nz = 1;
  std::string nodes;    // dataset path
  std::vector<double> times;
  std::vector<std::pair<std::string, std::string>> fields;         // (name, dataset) [T][nx][nz]
  std::vector<std::pair<std::string, std::string>> static_fields;  // (name, dataset) [nx][nz]
};

std::string xdmf_structured_2d(const XdmfGrid& g);

// A DataItem reading slice t of an HDF5 dataset of shape [T][slice...] (a time series), in the
// Xdmf 3 form "file:/path|start:stride:count:dataspace" that ParaView's default Xdmf3 reader
// understands. (The nested ItemType="HyperSlab" form is read by ParaView's legacy XDMF reader
// only: the Xdmf3 reader shows an empty grid; checked with ParaView 5.11, Debian 12.)
std::string xdmf_time_slice(const std::string& h5_file, const std::string& path, std::size_t t, std::size_t T,
                            const std::vector<std::size_t>& slice, const std::string& indent);

}  // namespace segflow::io
