// fields_<closure>.h5: one prediction's fields over time, the flow it ran in, its band and Monte
// Carlo check, the closure, the solver's statistics and the provenance; with the XDMF sidecar
// that opens it in ParaView. Both written atomically.
#pragma once

#include <filesystem>
#include <string>

#include "closures/closure.hpp"
#include "continuum/prediction.hpp"

namespace segflow::continuum {

void write_fields(const std::filesystem::path& h5, const std::string& resolved_scene, const std::string& command,
                  const Operator& m, const closures::Closure& closure, const Prediction& prediction,
                  const Numerics& numerics);

}  // namespace segflow::continuum
