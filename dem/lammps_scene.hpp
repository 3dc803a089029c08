// The shear cell of a scene (shear_cell.hpp, physics.md 1.3) as a LAMMPS run: the generated bed
// as a data file and the protocol as an input script for LAMMPS's GRANULAR package (docs/lammps.md),
// and the run's output read back into the records ShearCell keeps, so both engines' results go
// through one analysis (analyze_shear_record) and one dem_run.h5 layout.
//
// What maps onto what (atom types: 1 large, 2 small, 3 the lid):
//   contacts           pair_style granular, one pair_coeff per type pair (lammps_contact.hpp)
//   floor              fix wall/gran granular zplane 0, one per type (the wall's m_eff is the sphere's)
//   lid                a point mass M (type 3, excluded from every pair) carrying a flat granular
//                      wall: fix wall/gran/region on a plane region that moves with it. Its z obeys
//                      M z'' = F_particles - P_wall L W, F_particles read from the walls' per-atom
//                      contact forces (their "contacts" arrays); its x velocity is gammadot z while
//                      shearing (fix move, z left to the force), 0 while the bed settles
//   gravity            fix gravity on the bed
//   shear_stabilizer   fix addforce with F_x,k = -(K_s + m_k/tau_s)(v_x,k - gammadot z_k)
//   restoring_spring   fix spring couple between the species' centres of mass along z (with one
//                      diameter per species, the volume-weighted heights are the centres of mass)
//   species_drive      fix addforce along y on each species while shearing
// A scene with a part that has no equivalent here (a diameter spread, bumpy walls, no walls or no
// contacts) is refused, naming its key, rather than approximated.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dem/shear_cell.hpp"

namespace segflow::dem {

// The files of one LAMMPS run: the input script reads the data file by its name.
struct LammpsFiles {
  std::string input;  // in.segflow
  std::string data;   // bed.data
};
inline constexpr const char* kLammpsInput = "in.segflow";
inline constexpr const char* kLammpsData = "bed.data";
inline constexpr const char* kLammpsSeries = "series.txt";      // one row per sample while shearing
inline constexpr const char* kLammpsProfiles = "profiles.txt";  // window-averaged bins

// Why a scene cannot run on LAMMPS as segflow runs it: the scene key and the reason (allowed
// values included), or nothing. shear_cell_spec() refuses a scene with dem.engine = "lammps" so.
struct LammpsRefusal {
  std::string key, reason;
};
std::optional<LammpsRefusal> lammps_refusal(const ShearCellSpec& spec);

// The run of `cell` (a ShearCell before its preparation: its System holds the generated bed).
// Throws std::invalid_argument naming the scene key of a part LAMMPS cannot run as segflow does.
LammpsFiles lammps_shear_cell(const ShearCell& cell);

// Whether `lmp` is on the PATH.
bool lmp_installed();

// The shell command that runs dir's input with lmp, under mpirun for ranks > 1 (Open MPI's
// run-as-root permission included: CI runs as root), its log in dir/log.lammps.
std::string lammps_shell_command(const std::filesystem::path& dir, int ranks);

// The wall seconds of the last `run` in a LAMMPS log ("Loop time of T on P procs for N steps"),
// with its step count; throws std::runtime_error naming the log when there is none.
struct LammpsLoop {
  double seconds = 0.0;
  long long steps = 0;
  int procs = 0;
};
LammpsLoop last_lammps_loop(const std::filesystem::path& log);

// Reads dir/series.txt and dir/profiles.txt of a finished run of `cell`'s scene into a record.
// Throws std::runtime_error naming the file when one is missing, truncated or not of this scene.
ShearRecord read_lammps_record(const std::filesystem::path& dir, const ShearCell& cell);

}  // namespace segflow::dem
