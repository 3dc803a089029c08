// `segflow segregate RUNS... --closure closure.toml [-o DIR]`: the command line of the free-
// segregation test (validate/free_segregation_test.hpp).
#include "app/commands.hpp"
#include "io/progress.hpp"
#include "validate/free_segregation_test.hpp"

#include <memory>

namespace segflow::app {

using validate::SegregateRequest;

void register_segregate_commands(CLI::App& app, int& status) {
  static SegregateRequest q;
  CLI::App* cmd = app.add_subcommand(
      "segregate",
      "free segregation in the DEM against the continuum: reduces free-segregation runs (or a\n"
      "dem_profiles.h5) to c_l(z, t) and D, predicts them with every closure and drag (with bands),\n"
      "ranks the closures by their error; writes dem_profiles.h5, comparison.h5, comparison.csv");
  cmd->add_option("runs", q.inputs, "dem_run.h5 of each bed, or one dem_profiles.h5")->required()->check(CLI::ExistingFile);
  cmd->add_option("--closure", q.closure_file, "closure file (closure.toml) with the fitted closures and their errors")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--drag", q.drag_file, "measured drag closure (drag.toml of segflow transport): adds the \"measured\" drag")
      ->check(CLI::ExistingFile);
  cmd->add_option("--transport", q.transport_file,
                  "transport.h5 of segflow transport: D(z) measured in the drive runs at this c_l and gammadot\n"
                  "(default: D of the free-segregation beds' own MSD, one number)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--uniform-start", q.uniform_start,
                "start the predictions from a uniform column at t = 0 (default: from the beds' mean profile at\n"
                "their first snapshot)");
  cmd->add_option("-o,--output", q.out_dir, "output folder (default: results/free_segregation)");
  cmd->callback([&status] {
    status = run_guarded([] {
      // one progress line per stage of the test, on a terminal rewritten in place
      std::unique_ptr<io::ProgressLine> line;
      std::string stage;
      return validate::run_free_segregation_test(q, [&](const char* s, double f, const std::string& detail, bool done) {
        if (!line || stage != s) {
          stage = s;
          line = std::make_unique<io::ProgressLine>(std::string("  ") + s);
        }
        if (done) line->finish(detail);
        else line->update(f, detail);
      });
    });
  });
}

}  // namespace segflow::app
