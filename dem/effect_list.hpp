// The names of the DEM's effects, in one list: the scene schema offers exactly these
// (io/scene_schema.cpp) and dem::Effects parses exactly these (dem/system.cpp). Header-only, so
// the scene layer names them without linking the DEM.
#pragma once

#include <array>
#include <string_view>

namespace segflow::dem {

inline constexpr std::array<std::string_view, 6> kEffectNames = {"gravity",          "contacts",
                                                                 "walls",            "shear_stabilizer",
                                                                 "restoring_spring", "species_drive"};

}  // namespace segflow::dem
