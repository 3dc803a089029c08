// Every number of a report, computed here in C++ from the inputs (closures library for the
// model curves, the inputs for the measured points); the plotting layer only draws what
// write_report_data() stores, and the HTML tables print the same numbers.
//
// Sections: 1 F_hat vs c, 2 pressure fractions, 3 c_crit vs R, 4 segregation flux G(c),
// 5 continuum predictions per closure, 6 what accuracy costs, 7 provenance.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "closures/closure.hpp"
#include "closures/intruder.hpp"
#include "report/inputs.hpp"

namespace segflow::report {

struct ModelCurves {
  std::string model;   // tanh, linear, ...
  std::string label;   // legend text with its parameters
  std::vector<double> F_l, F_s, f_l, G;
};

struct MeasuredPoint {
  std::string file;      // calibration file
  std::size_t index = 0; // row in its /points datasets
  double c_l = 0, F_l = NAN, sigma_l = NAN, F_s = NAN, sigma_s = NAN, wall_seconds = 0, block_l = NAN;
  double sigma_autocorr_l = NAN, sigma_replica_l = NAN;  // the errors behind sigma_l (NaN: not recorded)
  std::int64_t replicas = 0, replicas_used = 0;          // 0: not recorded
  bool quality_ok = false;
};

// Sections 1, 2 and 4 at one size ratio.
struct ClosurePanel {
  double R = 1.0;
  std::string limits_source;            // where F_l0, F_s0 came from
  bool fitted = false;                  // F_l0, F_s0 from a tanh fit to DEM points
  closures::IntruderLimits limits;
  double F_l0_error = NAN, F_s0_error = NAN;
  closures::CriticalConcentrations crit{NAN, NAN}, crit_error{NAN, NAN}, paper_crit{NAN, NAN};
  std::vector<double> c;                // c_l grid
  std::vector<ModelCurves> models;
  // The paper's Eq. 4: plateaus F_i = F_i0 for c_i <= c_i,crit, and the sum-rule curves where the
  // other species is intruder-like (c_i >= 1 - c_j,crit); NaN outside their ranges.
  std::vector<double> plateau_l, plateau_s, balance_l, balance_s;
  std::vector<MeasuredPoint> points;
};

// Section 3: c_crit over R for the built-in intruder model and the paper's correlation, and the
// fitted values where DEM sweeps exist.
struct CriticalMap {
  std::vector<double> R, builtin_l, builtin_s, paper_l, paper_s;
  struct Fitted { double R, c_l, c_l_err, c_s, c_s_err; std::string file, law; };  // law: "spring" or "viscous"
  std::vector<Fitted> fitted;
};

// Section 5: one comparison = the fields files of one folder (one scene, several closures).
struct ContinuumComparison {
  std::string name;          // the folder
  std::string reference;     // closure the differences are taken against (tanh when present)
  bool two_d = false;
  std::vector<const Fields*> runs;
  struct Row {
    std::string closure, file;
    double final_index, final_time, max_diff, mean_abs_diff, wall_seconds, mass_drift;
    bool open_domain;
    double flux_imbalance;
    std::int64_t steps, rhs_evals, steady;
  };
  std::vector<Row> rows;
};

// Section 6, continuum part: one benchmark problem's rows.
struct CostTable {
  std::string file, scene;
  std::vector<std::size_t> rows;  // indices into the BenchTable
};

struct ReportData {
  std::vector<ClosurePanel> panels;      // sections 1, 2, 4 (one per R)
  CriticalMap critical;                  // section 3
  std::vector<ContinuumComparison> continuum;
  std::vector<MeasuredPoint> dem_cost;   // section 6, DEM part (every calibration point)
  std::vector<CostTable> continuum_cost;
  std::vector<std::string> notices;      // section-level notices (missing data)
};

ReportData compute_report(const Inputs& in);

// The plotter's input (report_data.h5, written atomically) and the list of figures it must draw.
struct FigureSpec {
  std::string name;     // file stem: fig_<name>.png
  std::string section;  // "forces", "partition", ...
  std::string caption;
};
std::vector<FigureSpec> figure_list(const ReportData& d, const Inputs& in);
void write_report_data(const ReportData& d, const Inputs& in, const std::vector<FigureSpec>& figs,
                       const std::filesystem::path& file);

}  // namespace segflow::report
