// The free-segregation test (docs/dem.md, "Free segregation"): does a closure calibrated in the
// restrained shear cell predict how the same bed un-mixes once released? The DEM runs of a
// free-segregation scene (cases/free_segregation_R2.toml) are reduced to c_l(z, t) and the species'
// vertical diffusivity (dem/free_segregation.hpp), averaged over the independent beds (errors: the
// replicas' scatter), and set against the 1D shear-layer continuum model at the same R, gammadot,
// depth and mean concentration, with every closure and drag model, each with its uncertainty band:
// the diffusivity the DEM measured (the beds' own, or the drive runs' D(z) of segflow transport),
// the measured drag when given, the start from the beds' own profile at their first snapshot.
//
// Inputs are dem_run.h5 files (each one bed), or one dem_profiles.h5 this stage wrote before (the
// reduced profiles, small enough to ship). Writes OUT/dem_profiles.h5, OUT/comparison.h5 and
// OUT/comparison.csv (the closures ranked by their error against the DEM), each atomically.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace segflow::validate {

struct SegregateRequest {
  std::vector<std::string> inputs;
  std::string closure_file, out_dir, drag_file, transport_file;
  bool uniform_start = false;
};

// progress(fraction, detail), called as the reduction and the predictions advance (may be empty).
using ProgressHook = std::function<void(const char* stage, double fraction, const std::string& detail, bool done)>;
// Prints the comparison and returns the exit status (0); throws io::SceneError for bad input.
int run_free_segregation_test(const SegregateRequest& request, const ProgressHook& progress);

}  // namespace segflow::validate
