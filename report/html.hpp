// The report page: one self-contained index.html (inline CSS, figures as files beside it).
// Every number printed from an input carries its source, so a reader (and the tests) can check
// it: <td data-h5-file="ABS PATH" data-h5="DATASET[INDEX]" or "OBJECT@ATTRIBUTE"
// data-value="%.17g">shown with 4 significant digits</td>.
#pragma once

#include <string>
#include <vector>

#include "report/inputs.hpp"
#include "report/sections.hpp"

namespace segflow::report {

struct Machine {
  std::string cpu, os;
  unsigned cores = 0;
  double memory_gib = 0.0;
};
Machine this_machine();

struct PageInputs {
  const ReportData* data = nullptr;
  const Inputs* inputs = nullptr;
  std::vector<FigureSpec> figures;     // those that were drawn
  std::vector<std::string> notices;    // everything the reader should know first
  Machine machine;
  std::string generated_utc, command;
  double seconds = 0.0;                // time to build the report (without plotting)
  double plot_seconds = 0.0;
};

std::string render_html(const PageInputs& page);

// Escapes & < > " for HTML text and attribute values.
std::string html_escape(const std::string& s);

}  // namespace segflow::report
