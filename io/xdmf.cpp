#include "io/xdmf.hpp"

#include <sstream>

namespace segflow::io {

std::string xdmf_time_slice(const std::string& h5_file, const std::string& path, std::size_t t, std::size_t T,
                            const std::vector<std::size_t>& slice, const std::string& indent) {
  std::ostringstream start, stride, count, space, dims;
  start << t;
  stride << 1;
  count << 1;
  space << T;
  for (std::size_t n : slice) {
    start << " 0";
    stride << " 1";
    count << " " << n;
    space << " " << n;
    dims << (dims.tellp() > 0 ? " " : "") << n;
  }
  return indent + "<DataItem Dimensions=\"" + dims.str() + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" +
         h5_file + ":" + path + "|" + start.str() + ":" + stride.str() + ":" + count.str() + ":" + space.str() +
         "</DataItem>\n";
}

std::string xdmf_structured_2d(const XdmfGrid& g) {
  std::ostringstream o;
  o.precision(17);
  const int T = static_cast<int>(g.times.size());
  const std::string cells = std::to_string(g.nx) + " " + std::to_string(g.nz);
  const std::string nodes = std::to_string(g.nx + 1) + " " + std::to_string(g.nz + 1);
  o << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (int t = 0; t < T; ++t) {
    o << "   <Grid Name=\"t" << t << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << g.times[static_cast<std::size_t>(t)] << "\"/>\n"
      << "    <Topology TopologyType=\"2DSMesh\" Dimensions=\"" << nodes << "\"/>\n"
      << "    <Geometry GeometryType=\"XY\">\n"
      << "     <DataItem Dimensions=\"" << (g.nx + 1) * (g.nz + 1) << " 2\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << g.h5_file << ":" << g.nodes << "</DataItem>\n    </Geometry>\n";
    for (const auto& [name, path] : g.fields)
      o << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << xdmf_time_slice(g.h5_file, path, static_cast<std::size_t>(t), static_cast<std::size_t>(T),
                           {static_cast<std::size_t>(g.nx), static_cast<std::size_t>(g.nz)}, "     ")
        << "    </Attribute>\n";
    for (const auto& [name, path] : g.static_fields)
      o << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "     <DataItem Dimensions=\"" << cells << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
        << g.h5_file << ":" << path << "</DataItem>\n    </Attribute>\n";
    o << "   </Grid>\n";
  }
  o << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return o.str();
}

}  // namespace segflow::io
