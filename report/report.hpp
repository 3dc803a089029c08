// `segflow report`: inputs -> numbers (C++) -> figures (matplotlib, a separate process that only
// draws) -> index.html. The report folder appears whole or not at all: it is built in a hidden
// sibling folder and renamed into place, replacing an older report only once the new one is done.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace segflow::report {

struct ReportOptions {
  std::filesystem::path output;  // the report folder
  std::string command;           // for the page's header
  bool quiet = false;
};

struct ReportSummary {
  std::filesystem::path index;   // output/index.html
  std::size_t figures = 0, figures_expected = 0;
  std::vector<std::string> notices;
};

// Throws std::invalid_argument for an input path that does not exist (nothing is written).
ReportSummary build_report(const std::vector<std::filesystem::path>& inputs, const ReportOptions& opt);

// The plotting script: $SEGFLOW_REPORT_SCRIPT, else share/segflow/plot_report.py beside the
// executable's folder, else the source tree's copy. Empty when none exists.
std::filesystem::path plot_script();

}  // namespace segflow::report
