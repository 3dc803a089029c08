// `segflow transport RUNS... [-o DIR] [--terms ...]`: the command line of the transport stage
// (calibrate/transport.hpp): the drag and the diffusivity measured in species-drive DEM runs.
#include "app/commands.hpp"
#include "calibrate/transport.hpp"

namespace segflow::app {

void register_transport_commands(CLI::App& app, int& status) {
  static calibrate::TransportRequest q;
  CLI::App* cmd = app.add_subcommand(
      "transport",
      "the drag and the vertical diffusivity measured in DEM runs of the species drive (cases/drag_R2.toml):\n"
      "K = w_l / alpha in the core, c_d of the Stokes-like drag, D whole-bed and per depth bin, replica\n"
      "errors; fits c_d(c_l, I); writes transport.h5, transport.csv and drag.toml");
  cmd->add_option("runs", q.runs, "dem_run.h5 of each species-drive run (two or more beds per setting)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", q.out_dir, "output folder (default: results/transport)");
  cmd->add_option("--terms", q.terms, "basis of c_d(c_l, I): any of 1, c_l, c_l^2, I (default: 1 c_l I)");
  cmd->callback([&status] { status = run_guarded([] { return calibrate::run_transport(q); }); });
}

}  // namespace segflow::app
