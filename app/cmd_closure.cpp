// `segflow closure table` and `segflow closure fit`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "io/closure_setup.hpp"
#include "app/commands.hpp"
#include "closures/fit.hpp"
#include "closures/intruder.hpp"
#include "io/atomic_file.hpp"
#include "io/closure_io.hpp"
#include "io/h5.hpp"
#include "io/scene_schema.hpp"
#include "io/version.hpp"

namespace segflow::app {

namespace fs = std::filesystem;
using closures::Closure;

namespace {

struct TableColumns {
  std::vector<double> F_l, F_s, f_l, f_s, G, dG;
};

TableColumns evaluate(const Closure& cl, const std::vector<double>& c) {
  TableColumns t;
  for (double x : c) {
    t.F_l.push_back(cl.F_l(x));
    t.F_s.push_back(cl.F_s(x));
    t.f_l.push_back(cl.f_l(x));
    t.f_s.push_back(cl.f_s(x));
    t.G.push_back(cl.G(x));
    t.dG.push_back(cl.dG_dc(x));
  }
  return t;
}

// Concentration of the largest segregation flux: the asymmetry of G(c) in one number.
double flux_peak(const std::vector<double>& c, const std::vector<double>& G) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < G.size(); ++i)
    if (G[i] > G[best]) best = i;
  return c[best];
}

void print_table(const io::ClosureSetup& s, const std::vector<double>& c, const std::vector<TableColumns>& cols) {
  std::printf("segflow closure table: size ratio R = %.4g\n", s.R);
  std::printf("  intruder limits  F_l0 = %.4f  F_s0 = %.4f   from %s\n", s.limits.F_l0, s.limits.F_s0,
              s.limits_source.c_str());
  const auto paper = closures::paper_critical(s.R);
  if (s.limits.F_l0 > 1.0) {
    const auto cc = closures::tanh_critical(s.limits);
    std::printf("  c_crit (tanh)    c_l,crit = %.3f  c_s,crit = %.3f\n", cc.c_l, cc.c_s);
  }
  std::printf("  c_crit (paper's correlation 0.74[1-exp(-0.54 d_i/d_j)])  c_l,crit = %.3f  c_s,crit = %.3f\n\n",
              paper.c_l, paper.c_s);
  std::printf("  F_hat_l | F_hat_s vs c_l\n  %-5s", "c_l");
  for (const Closure& cl : s.closures) std::printf(" | %-15s", cl.name());
  std::printf("\n");
  const std::size_t n = c.size();
  const std::size_t stride = n > 11 ? (n - 1) / 10 : 1;
  for (std::size_t i = 0; i < n; i += stride) {
    std::printf("  %-5.2f", c[i]);
    for (const TableColumns& t : cols) std::printf(" | %6.3f  %6.3f ", t.F_l[i], t.F_s[i]);
    std::printf("\n");
    if (i + stride >= n && i != n - 1) i = n - 1 - stride;  // always show c_l = 1
  }
  std::printf("\n  %-14s %-10s %-10s %-12s %s\n", "model", "F_l0", "F_s0", "G_max", "at c_l");
  for (std::size_t m = 0; m < s.closures.size(); ++m) {
    const auto lim = s.closures[m].limits();
    double gmax = 0.0;
    for (double g : cols[m].G) gmax = std::max(gmax, g);
    std::printf("  %-14s %-10.4f %-10.4f %-12.4f %.2f\n", s.closures[m].name(), lim.F_l0, lim.F_s0, gmax,
                flux_peak(c, cols[m].G));
  }
}

int closure_table(const SceneOptions& opt, const std::string& closure_file, bool quiet) {
  const io::Scene scene = load_scene(opt);
  const io::ClosureSetup s = io::closures_from_scene(scene, closure_file);
  const auto n = static_cast<std::size_t>(scene.integer("closure.points"));
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = static_cast<double>(i) / static_cast<double>(n - 1);
  std::vector<TableColumns> cols;
  for (const Closure& cl : s.closures) cols.push_back(evaluate(cl, c));

  const fs::path dir = output_dir(opt, scene);
  fs::create_directories(dir);
  const fs::path h5 = dir / "closure_table.h5", csv = dir / "closure_table.csv";

  io::H5Writer w(h5);
  io::write_provenance(w, scene.resolved_toml(), command_line());
  w.write("/closures/c_l", c, "1");
  w.attribute("/closures", "size_ratio", s.R);
  w.attribute("/closures", "F_l0", s.limits.F_l0);
  w.attribute("/closures", "F_s0", s.limits.F_s0);
  w.attribute("/closures", "limits_source", s.limits_source);
  const auto paper = closures::paper_critical(s.R);
  w.attribute("/closures", "paper_c_l_crit", paper.c_l);
  w.attribute("/closures", "paper_c_s_crit", paper.c_s);
  if (s.limits.F_l0 > 1.0) {
    const auto cc = closures::tanh_critical(s.limits);
    w.attribute("/closures", "tanh_c_l_crit", cc.c_l);
    w.attribute("/closures", "tanh_c_s_crit", cc.c_s);
  }
  std::ostringstream out;
  out.precision(12);
  out << "c_l";
  for (std::size_t m = 0; m < s.closures.size(); ++m) {
    const std::string g = std::string("/closures/") + s.closures[m].name();
    w.write(g + "/F_hat_l", cols[m].F_l, "1");
    w.write(g + "/F_hat_s", cols[m].F_s, "1");
    w.write(g + "/f_l", cols[m].f_l, "1");
    w.write(g + "/f_s", cols[m].f_s, "1");
    w.write(g + "/G", cols[m].G, "1");
    w.write(g + "/dG_dc", cols[m].dG, "1");
    for (const auto& [name, value] : s.closures[m].parameters()) w.attribute(g, name, value);
    for (const char* col : {"F_hat_l", "F_hat_s", "f_l", "f_s", "G", "dG_dc"})
      out << "," << s.closures[m].name() << "_" << col;
  }
  out << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    out << c[i];
    for (const TableColumns& t : cols)
      out << "," << t.F_l[i] << "," << t.F_s[i] << "," << t.f_l[i] << "," << t.f_s[i] << "," << t.G[i] << ","
          << t.dG[i];
    out << "\n";
  }
  w.commit();
  io::write_text_atomic(csv, out.str());

  if (!quiet) print_table(s, c, cols);
  std::printf("\nresults: %s\n         %s\n", h5.string().c_str(), csv.string().c_str());
  return kExitOk;
}

struct FitOptionsCli {
  std::string data;
  std::string species = "both";
  std::vector<std::string> models = {"tanh", "linear", "quadratic"};
  std::string output = "closure.toml";
  std::string default_model = "tanh";
  double size_ratio = 0.0;
};

int closure_fit(const FitOptionsCli& o) {
  const auto points = io::read_force_points(o.data);
  const closures::FitSpecies sp = o.species == "large"   ? closures::FitSpecies::large
                                  : o.species == "small" ? closures::FitSpecies::small
                                                         : closures::FitSpecies::both;
  std::vector<closures::FitResult> fits;
  for (const std::string& name : o.models) fits.push_back(closures::fit_closure(closures::model_from_name(name), points, sp));
  const closures::Model def = closures::model_from_name(o.default_model);
  bool have_default = false;
  for (const auto& f : fits) have_default |= f.closure.model() == def;
  if (!have_default)
    throw std::invalid_argument("--default-model " + o.default_model + " is not among the fitted --models");

  std::printf("segflow closure fit: %zu points from %s, %s-species data\n", points.size(), o.data.c_str(),
              o.species.c_str());
  for (const auto& f : fits) {
    std::printf("\n  %s: chi2/dof = %.4g (dof %d, p = %.2g), %d iterations\n", f.closure.name(), f.reduced_chi2, f.dof,
                f.p_value, f.iterations);
    if (f.error_scale > 1.0)
      std::printf("    errors below include the factor sqrt(chi2/dof) = %.3g (the points scatter more than their sigmas)\n",
                  f.error_scale);
    if (f.p_value < 0.01)
      std::printf("    WARNING: p < 0.01: the model does not describe these points within their errors, or the errors "
                  "are too small\n");
    for (std::size_t j = 0; j < f.values.size(); ++j)
      std::printf("    %-5s = %.6g +- %.2g\n", f.names[j].c_str(), f.values[j], f.errors[j]);
    if (f.closure.model() == closures::Model::tanh) {
      const closures::IntruderLimits lim{f.values[0], f.values[1]};
      const auto cc = closures::tanh_critical(lim);
      const auto ce = closures::tanh_critical_sigma(lim, f.covariance[0], f.covariance[1], f.covariance[3]);
      std::printf("    c_l,crit = %.3f +- %.3f   c_s,crit = %.3f +- %.3f\n", cc.c_l, ce.c_l, cc.c_s, ce.c_s);
    }
    std::printf("    residuals (F_hat - model)/sigma:");
    for (double r : f.residuals) std::printf(" %+.2f", r);
    std::printf("\n");
  }
  const std::optional<double> R = o.size_ratio > 0.0 ? std::optional<double>(o.size_ratio) : std::nullopt;
  const fs::path out(o.output);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  io::write_text_atomic(out, io::closure_file_text(fits, def, o.data, R));
  std::printf("\nresults: %s\n", out.string().c_str());
  return kExitOk;
}

}  // namespace

void register_closure_commands(CLI::App& app, int& status) {
  CLI::App* closure = app.add_subcommand("closure", "segregation-force closures: compare models, fit them to data");
  closure->require_subcommand(1);

  static SceneOptions table_opt;
  static std::string table_closure_file;
  static bool quiet = false;
  CLI::App* table = closure->add_subcommand(
      "table",
      "F_hat_l, F_hat_s, f_l, f_s, G(c) and dG/dc vs c_l for every model at the scene's size ratio;\n"
      "prints the comparison and writes closure_table.h5 and closure_table.csv");
  add_scene_options(table, table_opt);
  table->add_option("--closure", table_closure_file, "closure file (closure.toml) whose fitted models replace the defaults")
      ->check(CLI::ExistingFile);
  table->add_flag("-q,--quiet", quiet, "print only where the results are");
  table->callback([&status] { status = run_guarded([] { return closure_table(table_opt, table_closure_file, quiet); }); });

  static FitOptionsCli fit_opt;
  CLI::App* fit = closure->add_subcommand(
      "fit",
      "fit tanh, linear and quadratic closures to measured (species, c_l, F_hat, sigma) points by weighted\n"
      "Levenberg-Marquardt and write a closure file for later stages");
  fit->add_option("data", fit_opt.data, "CSV (species,c_l,F_hat,sigma) or HDF5 (/points/...) force points")
      ->required()
      ->check(CLI::ExistingFile);
  fit->add_option("--species", fit_opt.species, "fit large-species, small-species or both species' points")
      ->check(CLI::IsMember({"large", "small", "both"}))
      ->capture_default_str();
  fit->add_option("--models", fit_opt.models, "models to fit")
      ->delimiter(',')
      ->check(CLI::IsMember({"tanh", "linear", "quadratic"}))
      ->capture_default_str();
  fit->add_option("--default-model", fit_opt.default_model, "model later stages use from this file")
      ->check(CLI::IsMember({"tanh", "linear", "quadratic"}))
      ->capture_default_str();
  fit->add_option("--size-ratio", fit_opt.size_ratio, "size ratio R of the data, recorded in the file")
      ->check(CLI::Range(1.0, 5.0));
  fit->add_option("-o,--output", fit_opt.output, "closure file to write")->capture_default_str();
  fit->callback([&status] { status = run_guarded([] { return closure_fit(fit_opt); }); });
}

}  // namespace segflow::app
