#include "io/closure_setup.hpp"

#include <cmath>

#include "closures/intruder.hpp"
#include "io/closure_io.hpp"

namespace segflow::io {

using closures::Closure;
using closures::Model;

ClosureSetup closures_from_scene(const io::Scene& scene, const std::string& closure_file) {
  ClosureSetup out;
  out.R = scene.real("mixture.size_ratio");
  const bool custom = scene.string("closure.intruder") == "custom";
  for (const char* key : {"closure.F_l0", "closure.F_s0"}) {
    if (custom && !scene.has(key)) throw scene.error(key, "is required when closure.intruder = \"custom\"");
    if (!custom && scene.has(key))
      throw scene.error(key, "is only read when closure.intruder = \"custom\" (it is \"builtin\")");
  }
  if (custom) {
    out.limits = {scene.real("closure.F_l0"), scene.real("closure.F_s0")};
    out.limits_source = "scene (closure.F_l0, closure.F_s0)";
    try {
      Closure::tanh(out.limits.F_l0, out.limits.F_s0);
    } catch (const std::invalid_argument& e) {
      throw scene.error("closure.F_l0", e.what());
    }
  }

  io::ClosureFile fitted;
  if (!closure_file.empty()) fitted = io::read_closure_file(closure_file);
  if (!custom && !fitted.closures.count(Model::tanh)) {
    try {
      out.limits = closures::builtin_intruder_limits(out.R);
    } catch (const std::invalid_argument& e) {
      throw scene.error("mixture.size_ratio", std::string(e.what()) +
                                                  "; give closure.intruder = \"custom\" with closure.F_l0 and "
                                                  "closure.F_s0, or --closure with a fitted closure file");
    }
    out.limits_source = "builtin (Jing et al. 2020 single-intruder fit)";
  }
  auto from_file = [&](Model m) -> const Closure* {
    auto it = fitted.closures.find(m);
    return it == fitted.closures.end() ? nullptr : &it->second;
  };
  if (const Closure* t = from_file(Model::tanh)) {
    out.limits = t->limits();
    out.limits_source = closure_file + " (fitted tanh)";
  }

  const double B = scene.string("closure.linear_match") == "large" ? out.limits.F_l0 - 1.0
                                                                    : 1.0 - out.limits.F_s0;
  for (const std::string& name : scene.string_list("closure.models")) {
    const Model m = closures::model_from_name(name);
    if (const Closure* c = from_file(m)) {
      out.closures.push_back(*c);
      const auto cov = fitted.covariance.find(m);
      out.covariance.push_back(cov == fitted.covariance.end() ? std::vector<double>{} : cov->second);
      continue;
    }
    out.covariance.emplace_back();
    switch (m) {
      case Model::tanh: out.closures.push_back(Closure::tanh(out.limits.F_l0, out.limits.F_s0)); break;
      case Model::linear: out.closures.push_back(Closure::linear(B)); break;
      case Model::quadratic: out.closures.push_back(Closure::quadratic_matching(out.limits)); break;
      case Model::size_weighted: out.closures.push_back(Closure::size_weighted(out.R)); break;
      case Model::volume_weighted: out.closures.push_back(Closure::volume_weighted(out.R)); break;
      case Model::monodisperse: out.closures.push_back(Closure::monodisperse()); break;
    }
  }
  return out;
}

}  // namespace segflow::io
