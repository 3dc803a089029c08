// segflow: segregation forces in dense granular flows, from particles to plant-scale prediction.
#include <CLI/CLI.hpp>
#include <string>

#include "app/commands.hpp"
#include "io/version.hpp"

int main(int argc, char** argv) {
  using namespace segflow;
  app::set_command_line(argc, argv);
  CLI::App cli{
      "segflow: segregation forces in size-bidisperse granular flows (Duan et al., JFM 2022).\n"
      "DEM force meter (dem), closure fits to DEM sweeps (calibrate, closure fit), closure comparison\n"
      "(closure table), continuum predictions with any closure (solve), the HTML report (report), all of it\n"
      "at once (pipeline); benchmarks (bench).\n"
      "Run `segflow COMMAND --help` for each command."};
  cli.set_version_flag("--version", std::string("segflow ") + version() + " (git " + git_revision() + ")");
  cli.require_subcommand(1);
  int status = app::kExitOk;
  app::register_closure_commands(cli, status);
  app::register_scene_commands(cli, status);
  app::register_solve_commands(cli, status);
  app::register_calibrate_commands(cli, status);
  app::register_dem_commands(cli, status);
  app::register_report_commands(cli, status);
  app::register_pipeline_commands(cli, status);
  app::register_segregate_commands(cli, status);
  app::register_transport_commands(cli, status);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : app::kExitBadInput;
  }
  return status;
}
