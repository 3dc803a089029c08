#include "continuum/fields_file.hpp"

#include "io/atomic_file.hpp"
#include "io/h5.hpp"
#include "io/xdmf.hpp"

namespace segflow::continuum {

namespace fs = std::filesystem;

namespace {

std::vector<double> node_coordinates(const Grid& g) {
  // 1D columns are drawn one layer-depth wide so ParaView shows a readable strip.
  const double width = g.nx == 1 ? g.depth : g.length;
  std::vector<double> xz;
  for (int i = 0; i <= g.nx; ++i)
    for (int j = 0; j <= g.nz; ++j) {
      xz.push_back(width * i / g.nx);
      xz.push_back(g.zf(j));
    }
  return xz;
}

}  // namespace

void write_fields(const fs::path& h5, const std::string& resolved_scene, const std::string& command, const Operator& m,
                  const closures::Closure& cl, const Prediction& s, const Numerics& numerics) {
  const Grid& g = m.physics().grid;
  const std::size_t nx = static_cast<std::size_t>(g.nx), nz = static_cast<std::size_t>(g.nz);
  const std::size_t T = s.traj.times.size();
  io::H5Writer w(h5);
  io::write_provenance(w, resolved_scene, command);
  std::vector<double> xc, zc, xf, zf;
  for (int i = 0; i < g.nx; ++i) xc.push_back(g.xc(i));
  for (int i = 0; i <= g.nx; ++i) xf.push_back(g.xf(i));
  for (int j = 0; j < g.nz; ++j) zc.push_back(g.zc(j));
  for (int j = 0; j <= g.nz; ++j) zf.push_back(g.zf(j));
  w.write("/grid/x", xc, "m");
  w.write("/grid/z", zc, "m");
  w.write("/grid/x_faces", xf, "m");
  w.write("/grid/z_faces", zf, "m");
  w.write("/grid/nodes", node_coordinates(g), "m", {(nx + 1) * (nz + 1), 2});
  std::vector<double> all;
  for (const auto& f : s.traj.fields) all.insert(all.end(), f.begin(), f.end());
  w.write("/fields/c", all, "1", {T, nx, nz});
  w.write("/fields/time", s.traj.times, "s");
  w.write("/fields/u", m.physics().u_cell, "m/s", {nx, nz});
  w.write("/fields/shear_rate", m.physics().shear_rate, "1/s", {nx, nz});
  if (!m.physics().active.empty()) {  // cells outside the domain (the tumbler's corners)
    std::vector<std::int64_t> act(m.physics().active.begin(), m.physics().active.end());
    w.write("/fields/active", act, "1", {nx, nz});
  }
  w.write("/series/time", s.traj.times, "s");
  w.write("/series/mass", s.traj.mass, g.nx == 1 ? "m" : "m^2");
  w.write("/series/residual", s.traj.residual, "1/s");
  if (g.nx == 1) {
    w.write("/series/segregation_index", s.index, "1");
  } else {
    // 2D: of the outflow (open domains) or of the whole domain (closed: the tumbler), per output
    std::vector<double> series;
    for (const auto& f : s.traj.fields) series.push_back(scene_index(m, f));
    w.write("/series/segregation_index", series, "1");
    w.write("/profiles/x", xc, "m");
    w.write("/profiles/segregation_index", s.index, "1");
    w.attribute("/profiles/segregation_index", "outflow_segregation_index", s.outflow_index);
  }
  if (s.band) {
    const Band& b = *s.band;
    const std::size_t np = b.parameters.size();
    std::vector<double> sig, sens;
    for (const auto& f : b.sigma) sig.insert(sig.end(), f.begin(), f.end());
    for (const auto& f : s.traj.sensitivities.back()) sens.insert(sens.end(), f.begin(), f.end());
    w.write("/bands/sigma", sig, "1", {T, nx, nz});
    w.attribute("/bands/sigma", "definition", std::string("first-order standard deviation of c from the parameters' "
                                                          "covariance: sqrt(s^T Sigma s), s = dc/dp (CVODES)"));
    w.write("/bands/parameters", b.parameters.names);
    w.write("/bands/values", b.parameters.values, "1");
    w.write("/bands/covariance", b.parameters.covariance, "1", {np, np});
    w.write("/bands/sensitivity", sens, "1", {np, nx, nz});
    w.attribute("/bands/sensitivity", "definition", std::string("dc/dp_i of the final field, per parameter"));
    w.write("/bands/index_gradient", b.index_gradient, "1");
    w.write("/series/segregation_index_sigma", b.index_sigma, "1");
    if (b.draws > 0) {
      w.write("/bands/monte_carlo_sigma", b.mc_sigma, "1", {nx, nz});
      w.attribute("/bands/monte_carlo_sigma", "draws", std::int64_t{b.draws});
      w.attribute("/bands/monte_carlo_sigma", "redrawn", std::int64_t{b.rejected});
      w.attribute("/bands/monte_carlo_sigma", "index_sigma", b.mc_index_sigma);
      w.attribute("/bands/monte_carlo_sigma", "index_mean", b.mc_index_mean);
    }
  }
  w.group("/closure");
  w.attribute("/closure", "model", std::string(cl.name()));
  for (const auto& [k, v] : cl.parameters()) w.attribute("/closure", k, v);
  w.attribute("/closure", "F_l0", cl.limits().F_l0);
  w.attribute("/closure", "F_s0", cl.limits().F_s0);
  w.group("/solver");
  const SolverStats& st = s.traj.stats;
  w.attribute("/solver", "integrator", std::string(integrator_name(numerics.integrator)));
  w.attribute("/solver", "reconstruction", std::string(reconstruction_name(numerics.reconstruction)));
  w.attribute("/solver", "rtol", numerics.rtol);
  w.attribute("/solver", "atol", numerics.atol);
  w.attribute("/solver", "steps", std::int64_t{st.steps});
  w.attribute("/solver", "rhs_evals_explicit", std::int64_t{st.rhs_explicit});
  w.attribute("/solver", "rhs_evals_implicit", std::int64_t{st.rhs_implicit});
  w.attribute("/solver", "jacobian_evals", std::int64_t{st.jac_evals});
  w.attribute("/solver", "linear_setups", std::int64_t{st.lin_setups});
  w.attribute("/solver", "nonlinear_iterations", std::int64_t{st.nonlin_iters});
  w.attribute("/solver", "nonlinear_convergence_failures", std::int64_t{st.nonlin_conv_fails});
  w.attribute("/solver", "error_test_failures", std::int64_t{st.err_test_fails});
  w.attribute("/solver", "steady", std::int64_t{s.traj.steady});
  w.attribute("/solver", "method", s.traj.method);  // newton: /fields/time holds 0 and the pseudo time
  w.attribute("/solver", "mass_drift", s.traj.mass_drift);
  w.attribute("/solver", "flux_imbalance", s.traj.flux_imbalance);
  w.attribute("/solver", "closed_domain", std::int64_t{m.closed_domain() ? 1 : 0});  // which of the two balances applies
  w.attribute("/solver", "wall_seconds", s.traj.wall_seconds);
  w.attribute("/solver", "sundials_statistics", st.table);
  w.commit();

  io::XdmfGrid x;
  x.h5_file = h5.filename().string();
  x.nx = g.nx;
  x.nz = g.nz;
  x.nodes = "/grid/nodes";
  x.times = s.traj.times;
  x.fields = {{"c_l", "/fields/c"}};
  x.static_fields = {{"u", "/fields/u"}, {"shear_rate", "/fields/shear_rate"}};
  fs::path xdmf = h5;
  xdmf.replace_extension(".xdmf");
  io::write_text_atomic(xdmf, io::xdmf_structured_2d(x));
}

}  // namespace segflow::continuum
