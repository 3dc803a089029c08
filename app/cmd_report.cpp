// `segflow report INPUTS... -o DIR`: an HTML report of whatever results the inputs hold.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "report/report.hpp"

namespace segflow::app {

namespace {

struct ReportCli {
  std::vector<std::string> inputs;
  std::string output = "results/report";
  bool quiet = false;
};

int report_command(const ReportCli& o) {
  std::vector<std::filesystem::path> paths(o.inputs.begin(), o.inputs.end());
  report::ReportOptions opt;
  opt.output = o.output;
  opt.command = command_line();
  opt.quiet = o.quiet;
  const report::ReportSummary s = report::build_report(paths, opt);
  if (!o.quiet)
    for (const std::string& n : s.notices) std::printf("  notice: %s\n", n.c_str());
  std::printf("report: %s (%zu of %zu figures)\n", s.index.string().c_str(), s.figures, s.figures_expected);
  return kExitOk;
}

}  // namespace

void register_report_commands(CLI::App& app, int& status) {
  static ReportCli cli;
  CLI::App* cmd = app.add_subcommand(
      "report",
      "HTML report (figures + tables) from segflow HDF5 results: F_hat vs c with the fits, pressure fractions,\n"
      "c_crit vs R, G(c), continuum predictions per closure, accuracy vs cost, provenance. Folders are searched\n"
      "for *.h5; unreadable or partial files are skipped with a notice");
  cmd->add_option("inputs", cli.inputs, "result files (.h5) or folders")->required();
  cmd->add_option("-o,--output", cli.output, "report folder (written whole, then renamed into place)")->capture_default_str();
  cmd->add_flag("-q,--quiet", cli.quiet, "print only where the report is");
  cmd->callback([&status] { status = run_guarded([] { return report_command(cli); }); });
}

}  // namespace segflow::app
