#include "io/drag_io.hpp"

#include <sstream>
#include <stdexcept>

#include "io/scene.hpp"
#include "io/scene_schema.hpp"
#include "io/version.hpp"

namespace segflow::io {

namespace {
std::string number_list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + format_value(v[k]);
  return s + "]";
}
}  // namespace

std::string drag_file_text(const closures::DragFit& fit, double size_ratio, double I_min, double I_max, int points,
                           const std::string& source) {
  std::ostringstream o;
  o << "# segflow drag file: the drag coefficient c_d(c_l, I) measured in the DEM by the species drive\n"
    << "# (docs/physics.md 5): K = rho g d_l^2 gammadot / (6 c_d mu(I) p), w_l = K (F_hat_l - 1).\n"
    << "# Errors: the covariance of a weighted linear least-squares fit to the replicas' means, times\n"
    << "# max(1, chi2/dof) where the points scatter more than their errors.\n\n"
    << "[drag]\nmodel = \"stokes_cd\"\n"
    << "size_ratio = " << format_value(size_ratio) << "\n"
    << "terms = [";
  for (std::size_t k = 0; k < fit.closure.terms.size(); ++k)
    o << (k ? ", " : "") << "\"" << closures::drag_term_name(fit.closure.terms[k]) << "\"";
  o << "]\n"
    << "coefficients = " << number_list(fit.closure.coefficients) << "\n"
    << "covariance = " << number_list(fit.closure.covariance) << "\n"
    << "I_min = " << format_value(I_min) << "\nI_max = " << format_value(I_max) << "\n"
    << "reduced_chi2 = " << format_value(fit.reduced_chi2) << "\n"
    << "p_value = " << format_value(fit.p_value) << "\n"
    << "points = " << points << "\n"
    << "source = " << format_value(source) << "\n"
    << "written_by = " << format_value(std::string("segflow ") + version() + " (" + git_revision() + ")") << "\n";
  return o.str();
}

DragFile read_drag_file(const std::string& path) {
  const Scene s = load_scene_file(path, drag_file_schema());
  DragFile f;
  f.resolved_text = s.resolved_toml();
  f.size_ratio = s.real("drag.size_ratio");
  f.I_min = s.real("drag.I_min");
  f.I_max = s.real("drag.I_max");
  if (!(f.I_max >= f.I_min)) throw s.error("drag.I_max", "must be at least drag.I_min");
  try {
    for (const std::string& t : s.string_list("drag.terms")) f.closure.terms.push_back(closures::drag_term_from_name(t));
  } catch (const std::invalid_argument& e) {
    throw s.error("drag.terms", e.what());
  }
  f.closure.coefficients = s.real_list("drag.coefficients");
  if (f.closure.coefficients.size() != f.closure.terms.size())
    throw s.error("drag.coefficients", "has " + std::to_string(f.closure.coefficients.size()) + " values for " +
                                           std::to_string(f.closure.terms.size()) + " terms");
  if (s.has("drag.covariance")) f.closure.covariance = s.real_list("drag.covariance");
  const std::size_t n = f.closure.terms.size();
  if (!f.closure.covariance.empty() && f.closure.covariance.size() != n * n)
    throw s.error("drag.covariance", "has " + std::to_string(f.closure.covariance.size()) + " values; " +
                                         std::to_string(n) + " terms need " + std::to_string(n * n));
  try {
    f.closure.validate(f.I_min, f.I_max);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw s.error(what.find("covariance") != std::string::npos || what.find("variance") != std::string::npos
                      ? "drag.covariance"
                      : (what.find("term") != std::string::npos ? "drag.terms" : "drag.coefficients"),
                  what);
  }
  return f;
}

}  // namespace segflow::io
