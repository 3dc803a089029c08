#include "io/closure_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "closures/intruder.hpp"
#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/scene.hpp"
#include "io/scene_schema.hpp"
#include "io/version.hpp"

namespace segflow::io {

using closures::Closure;
using closures::FitResult;
using closures::ForcePoint;
using closures::Model;
using closures::Species;

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

double parse_number(const std::string& text, const std::string& where, const std::string& column) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw SceneError(where + ": column '" + column + "' = \"" + text + "\" is not a finite number");
  return v;
}

bool looks_like_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

std::vector<ForcePoint> read_points_h5(const std::string& path) {
  H5Reader r(path);
  const auto c = r.doubles("/points/c_l");
  const auto Fl = r.doubles("/points/F_hat_l"), sl = r.doubles("/points/sigma_l");
  const auto Fs = r.doubles("/points/F_hat_s"), ss = r.doubles("/points/sigma_s");
  if (Fl.size() != c.size() || sl.size() != c.size() || Fs.size() != c.size() || ss.size() != c.size())
    throw SceneError(path + ": the datasets under /points differ in length");
  // a calibration marks the points with no run that passed its checks; they are not data
  std::vector<std::int64_t> ok;
  if (r.exists("/points/quality_ok")) ok = r.integers("/points/quality_ok");
  if (!ok.empty() && ok.size() != c.size()) throw SceneError(path + ": the datasets under /points differ in length");
  std::vector<ForcePoint> pts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!ok.empty() && ok[k] == 0) continue;
    // A species absent from a run (c_i = 0) has no force: stored as NaN and skipped.
    if (c[k] > 0.0 && std::isfinite(Fl[k])) pts.push_back({Species::large, c[k], Fl[k], sl[k]});
    if (c[k] < 1.0 && std::isfinite(Fs[k])) pts.push_back({Species::small, c[k], Fs[k], ss[k]});
  }
  return pts;
}

}  // namespace

std::vector<ForcePoint> read_force_points(const std::string& path) {
  if (looks_like_hdf5(path)) return read_points_h5(path);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the force-point file");
  std::string line;
  int lineno = 0;
  std::vector<std::string> header;
  int col_sp = -1, col_c = -1, col_F = -1, col_sig = -1;
  std::vector<ForcePoint> pts;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(lineno);
    if (t.find('\0') != std::string::npos) throw SceneError(where + ": not a text CSV file");
    const auto cells = split_csv(t);
    if (header.empty()) {
      header = cells;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string& h = cells[i];
        const int idx = static_cast<int>(i);
        if (h == "species") col_sp = idx;
        else if (h == "c_l" || h == "c") col_c = idx;
        else if (h == "F_hat") col_F = idx;
        else if (h == "sigma") col_sig = idx;
        else throw SceneError(where + ": unknown column '" + h + "' (expected species, c_l, F_hat, sigma)");
      }
      if (col_sp < 0 || col_c < 0 || col_F < 0 || col_sig < 0)
        throw SceneError(where + ": the header must name the columns species, c_l, F_hat and sigma");
      continue;
    }
    if (cells.size() != header.size())
      throw SceneError(where + ": " + std::to_string(cells.size()) + " columns, the header has " +
                       std::to_string(header.size()));
    ForcePoint p;
    const std::string& sp = cells[static_cast<std::size_t>(col_sp)];
    if (sp == "large" || sp == "l") p.species = Species::large;
    else if (sp == "small" || sp == "s") p.species = Species::small;
    else throw SceneError(where + ": species = \"" + sp + "\"; allowed: large, l, small, s");
    p.c_l = parse_number(cells[static_cast<std::size_t>(col_c)], where, "c_l");
    p.F_hat = parse_number(cells[static_cast<std::size_t>(col_F)], where, "F_hat");
    p.sigma = parse_number(cells[static_cast<std::size_t>(col_sig)], where, "sigma");
    if (p.c_l < 0.0 || p.c_l > 1.0) throw SceneError(where + ": c_l must be in [0, 1]");
    if (!(p.sigma > 0.0)) throw SceneError(where + ": sigma must be > 0");
    pts.push_back(p);
  }
  if (header.empty()) throw SceneError(path + ": empty force-point file (no header, no data)");
  if (pts.empty()) throw SceneError(path + ": no data rows after the header");
  return pts;
}

std::string closure_file_text(const std::vector<FitResult>& fits, Model model, const std::string& source,
                              std::optional<double> size_ratio) {
  std::ostringstream o;
  o.precision(17);
  o << "# segflow closure file: fitted segregation-force closures (physics.md section 3).\n"
    << "# Errors are standard errors from the covariance (J^T J)^-1 of the sigma-weighted fit, times\n"
    << "# sqrt(max(1, chi2/dof)) where the points scatter more than their sigmas.\n\n"
    << "[closure]\nmodel = \"" << closures::model_name(model) << "\"\n";
  if (size_ratio) o << "size_ratio = " << format_value(*size_ratio) << "\n";
  o << "source = " << format_value(source) << "\n"
    << "written_by = " << format_value(std::string("segflow ") + version() + " (" + git_revision() + ")") << "\n";
  for (const FitResult& f : fits) {
    o << "\n[" << closures::model_name(f.closure.model()) << "]\n";
    for (std::size_t j = 0; j < f.values.size(); ++j)
      o << f.names[j] << " = " << format_value(f.values[j]) << "\n"
        << f.names[j] << "_error = " << format_value(f.errors[j]) << "\n";
    if (f.values.size() == 2) o << "covariance = " << format_value(f.covariance[1]) << "\n";
    o << "reduced_chi2 = " << format_value(f.reduced_chi2) << "\n"
      << "points = " << f.points.size() << "\n"
      << "species = \"" << closures::fit_species_name(f.species) << "\"\n";
    if (f.closure.model() == Model::tanh) {
      const closures::IntruderLimits lim{f.values[0], f.values[1]};
      const auto cc = closures::tanh_critical(lim);
      const auto ce = closures::tanh_critical_sigma(lim, f.covariance[0], f.covariance[1], f.covariance[3]);
      o << "c_l_crit = " << format_value(cc.c_l) << "\nc_l_crit_error = " << format_value(ce.c_l) << "\n"
        << "c_s_crit = " << format_value(cc.c_s) << "\nc_s_crit_error = " << format_value(ce.c_s) << "\n";
    }
  }
  return o.str();
}

ClosureFile read_closure_file(const std::string& path) {
  const Scene s = load_scene_file(path, closure_file_schema());
  ClosureFile out;
  out.resolved_text = s.resolved_toml();
  if (s.has("closure.size_ratio")) out.size_ratio = s.real("closure.size_ratio");
  auto need = [&](const std::string& key) {
    if (!s.has(key)) throw s.error(key, "missing; a [" + key.substr(0, key.find('.')) + "] table needs it");
    return s.real(key);
  };
  try {
    if (s.has("tanh.F_l0") || s.has("tanh.F_s0"))
      out.closures.emplace(Model::tanh, Closure::tanh(need("tanh.F_l0"), need("tanh.F_s0")));
    if (s.has("linear.B")) out.closures.emplace(Model::linear, Closure::linear(s.real("linear.B")));
    if (s.has("quadratic.a") || s.has("quadratic.b"))
      out.closures.emplace(Model::quadratic, Closure::quadratic(need("quadratic.a"), need("quadratic.b")));
  } catch (const std::invalid_argument& e) {
    throw SceneError(path + ": " + e.what());
  }
  for (const auto& [model, closure] : out.closures) {
    const std::string table = closures::model_name(model);
    const auto params = closure.parameters();
    std::vector<double> sd;
    std::string missing;
    for (const auto& [name, value] : params) {
      const std::string key = table + "." + name + "_error";
      if (s.has(key)) sd.push_back(s.real(key));
      else if (missing.empty()) missing = key;
    }
    if (sd.empty()) continue;  // no errors given: no band
    if (!missing.empty()) throw s.error(missing, "missing: give every parameter's error or none");
    const std::size_t m = params.size();
    std::vector<double> cov(m * m, 0.0);
    for (std::size_t i = 0; i < m; ++i) cov[i * m + i] = sd[i] * sd[i];
    if (m == 2) {
      const std::string key = table + ".covariance";
      if (!s.has(key)) throw s.error(key, "missing: two parameters with errors need their covariance");
      const double c = s.real(key);
      if (std::fabs(c) > sd[0] * sd[1] * (1.0 + 1e-12))
        throw s.error(key, "exceeds the product of the two errors (|correlation| must be <= 1)");
      cov[1] = cov[2] = c;
    }
    out.covariance.emplace(model, std::move(cov));
  }
  out.model = closures::model_from_name(s.string("closure.model"));
  const bool parameter_free = out.model == Model::size_weighted || out.model == Model::volume_weighted ||
                              out.model == Model::monodisperse;
  if (!parameter_free && !out.closures.count(out.model))
    throw s.error("closure.model", std::string("names '") + closures::model_name(out.model) +
                                       "' but the file has no [" + closures::model_name(out.model) + "] parameters");
  return out;
}

}  // namespace segflow::io
