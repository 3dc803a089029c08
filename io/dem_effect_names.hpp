// The names of the DEM's effects, in one list: the scene schema offers exactly these
// (io/scene_schema.cpp) and dem::Effects parses exactly these (dem/system.cpp). It lives in the
// scene layer so that io/ needs nothing of dem/ (the layering of docs/architecture.md); header-only,
// so the DEM core includes it without linking the scene layer.
#pragma once

#include <array>
#include <string_view>

namespace segflow::io {

inline constexpr std::array<std::string_view, 6> kDemEffectNames = {"gravity",          "contacts",
                                                                 "walls",            "shear_stabilizer",
                                                                 "restoring_spring", "species_drive"};

}  // namespace segflow::io
