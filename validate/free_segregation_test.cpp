#include "validate/free_segregation_test.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>
#include <sstream>

#include "closures/closure.hpp"
#include "closures/statistics.hpp"
#include "continuum/flows.hpp"
#include "continuum/integrate.hpp"
#include "calibrate/dem_run_file.hpp"
#include "calibrate/transport.hpp"
#include "continuum/sensitivity.hpp"
#include "dem/free_segregation.hpp"
#include "dem/scene_spec.hpp"
#include "io/atomic_file.hpp"
#include "io/closure_io.hpp"
#include "io/drag_io.hpp"
#include "io/h5.hpp"
#include "io/scene_options.hpp"
#include "io/scene_schema.hpp"

namespace segflow::validate {

namespace fs = std::filesystem;
using namespace continuum;
using io::command_line;

namespace {

// MSD fit range: past the caged start (tau >> 1/gammadot = 0.1 s at 10/s) and well below the
// depth's bound (2 D tau << h^2 / 6 at tau = 1 s: 7.5e-6 against 1.7e-4 m^2).
constexpr double kTauMin = 0.3, kTauMax = 1.0;
// Profiles are averaged over windows of this length before replicas are compared.
constexpr double kWindow = 1.0;
// The core the prediction is judged in: bins whose centres lie this many large diameters from
// floor and lid (the walls layer the grains within about one, which no 1D model has).
constexpr double kCoreMargin = 2.0;

// One bed, reduced.
struct Bed {
  std::string source;
  std::int64_t seed = 0;
  double c_l = 0.0, height = 0.0, wall_seconds = 0.0;
  std::vector<double> time;               // snapshot times [s]
  std::vector<std::vector<double>> c_l_z, phi_z;  // [snapshot][bin]
  dem::Displacement msd;
  double D_large = 0.0, D_small = 0.0, D_all = 0.0;  // [m^2/s]
};

// What every bed shares (from the first run's scene; the others must agree).
struct Setting {
  std::string scene;  // resolved scene text of the first run
  double R = 2.0, shear_rate = 10.0, d_l = 0.004, density = 1000.0, P_wall = 0.0;
  double area = 0.0, bin = 0.0, height = 0.0;
};

double mean_of(const std::vector<double>& v) { return closures::sample_mean(v); }
double se_of(const std::vector<double>& v) { return closures::standard_error_of_mean(v); }

Setting setting_of(const io::Scene& scene) {
  const dem::ShearCellSpec spec = dem::shear_cell_spec(scene);
  if (!spec.release_spring_at_shear && spec.effects.restoring_spring)
    throw io::SceneError(scene.file() + ": the restoring spring acts during shear (dem.restoring_spring.acts = "
                         "\"always\"): this bed is held mixed and cannot segregate freely");
  Setting s;
  s.scene = scene.resolved_toml();
  s.R = spec.bed.size_ratio;
  s.shear_rate = spec.physics.shear_rate;
  s.d_l = spec.bed.d_l;
  s.density = spec.bed.density;
  s.P_wall = spec.bed.density * spec.overburden_solid_fraction * spec.physics.gravity * spec.overburden_depth;
  s.area = spec.bed.length * spec.bed.width;
  s.bin = spec.profile_bin;
  return s;
}

// A dem_run.h5 of a free-segregation scene, reduced to its concentration history and MSD.
Bed reduce_run(const fs::path& path, Setting& setting, bool first) {
  const calibrate::DemRunFile f = calibrate::read_dem_run(path, true);
  const Setting here = setting_of(f.scene);
  if (first) setting = here;
  else if (std::fabs(here.R - setting.R) > 1e-12 || std::fabs(here.shear_rate - setting.shear_rate) > 1e-12 ||
           std::fabs(here.area - setting.area) > 1e-12 * setting.area)
    throw io::SceneError(path.string() + ": another mixture, shear rate or box than the first run's");
  Bed b;
  b.source = path.string();
  b.seed = f.scene.integer("dem.seed");
  b.c_l = f.c_l;
  b.wall_seconds = f.wall_seconds;
  b.height = f.lid_height;
  const dem::SnapshotSeries& s = f.snapshots;
  b.time = s.time;
  // the bins are set by the first bed's height; every bed is binned the same way below
  if (first) setting.height = b.height;
  const dem::ConcentrationHistory h = dem::concentration_history(s, setting.bin, setting.height, setting.area);
  b.c_l_z = h.c_l;
  b.phi_z = h.phi;
  // the diffusivity where the bed is nearly steady: origins in the run's last third
  b.msd = dem::vertical_msd(s, s.time.back() * 2.0 / 3.0, 2.0);
  b.D_large = dem::diffusivity(b.msd.lag, b.msd.msd_large, kTauMin, kTauMax);
  b.D_small = dem::diffusivity(b.msd.lag, b.msd.msd_small, kTauMin, kTauMax);
  // both species together, weighted by their volumes
  double vl = 0.0, vs = 0.0;
  for (double d : s.d_large) vl += d * d * d;
  for (double d : s.d_small) vs += d * d * d;
  b.D_all = (vl * b.D_large + vs * b.D_small) / (vl + vs);
  return b;
}

std::vector<double> flatten(const std::vector<std::vector<double>>& m) {
  std::vector<double> out;
  for (const auto& r : m) out.insert(out.end(), r.begin(), r.end());
  return out;
}

void write_beds(const fs::path& h5, const Setting& st, const std::vector<Bed>& beds, const std::vector<double>& z) {
  io::H5Writer w(h5);
  io::write_provenance(w, st.scene, command_line());
  w.group("/free_segregation");
  const std::string g = "/free_segregation";
  w.attribute(g, "size_ratio", st.R);
  w.attribute(g, "shear_rate", st.shear_rate);
  w.attribute(g, "d_l", st.d_l);
  w.attribute(g, "density", st.density);
  w.attribute(g, "lid_pressure", st.P_wall);
  w.attribute(g, "area", st.area);
  w.attribute(g, "bin", st.bin);
  w.attribute(g, "height", st.height);
  w.attribute(g, "binning", std::string("exact slab volumes of the spheres (dem/free_segregation.hpp)"));
  w.write(g + "/z", z, "m");
  for (std::size_t k = 0; k < beds.size(); ++k) {
    const Bed& b = beds[k];
    const std::string p = g + "/bed_" + std::to_string(k);
    const std::size_t T = b.time.size(), nb = z.size();
    w.write(p + "/time", b.time, "s");
    w.write(p + "/c_l", flatten(b.c_l_z), "1", {T, nb});
    w.write(p + "/solid_fraction", flatten(b.phi_z), "1", {T, nb});
    w.write(p + "/msd_lag", b.msd.lag, "s");
    w.write(p + "/msd_large", b.msd.msd_large, "m^2");
    w.write(p + "/msd_small", b.msd.msd_small, "m^2");
    w.attribute(p, "source", b.source);
    w.attribute(p, "seed", b.seed);
    w.attribute(p, "c_l", b.c_l);
    w.attribute(p, "lid_height_mean", b.height);
    w.attribute(p, "wall_seconds", b.wall_seconds);
    w.attribute(p, "D_large", b.D_large);
    w.attribute(p, "D_small", b.D_small);
    w.attribute(p, "D_all", b.D_all);
  }
  w.attribute(g, "beds", static_cast<std::int64_t>(beds.size()));
  w.commit();
}

std::vector<std::vector<double>> unflatten(const std::vector<double>& v, std::size_t cols) {
  std::vector<std::vector<double>> m;
  for (std::size_t k = 0; k + cols <= v.size(); k += cols) m.emplace_back(v.begin() + static_cast<long>(k), v.begin() + static_cast<long>(k + cols));
  return m;
}

std::vector<Bed> read_beds(const fs::path& path, Setting& st, std::vector<double>& z) {
  const io::H5Reader r(path);
  const std::string g = "/free_segregation";
  st.scene = r.attribute_string("/", "scene");
  st.R = r.attribute_double(g, "size_ratio");
  st.shear_rate = r.attribute_double(g, "shear_rate");
  st.d_l = r.attribute_double(g, "d_l");
  st.density = r.attribute_double(g, "density");
  st.P_wall = r.attribute_double(g, "lid_pressure");
  st.area = r.attribute_double(g, "area");
  st.bin = r.attribute_double(g, "bin");
  st.height = r.attribute_double(g, "height");
  z = r.doubles(g + "/z");
  std::vector<Bed> beds;
  const auto n = r.attribute_int(g, "beds");
  for (std::int64_t k = 0; k < n; ++k) {
    const std::string p = g + "/bed_" + std::to_string(k);
    Bed b;
    b.source = r.attribute_string(p, "source");
    b.seed = r.attribute_int(p, "seed");
    b.c_l = r.attribute_double(p, "c_l");
    b.height = r.attribute_double(p, "lid_height_mean");
    b.wall_seconds = r.attribute_double(p, "wall_seconds");
    b.D_large = r.attribute_double(p, "D_large");
    b.D_small = r.attribute_double(p, "D_small");
    b.D_all = r.attribute_double(p, "D_all");
    b.time = r.doubles(p + "/time");
    b.c_l_z = unflatten(r.doubles(p + "/c_l"), z.size());
    b.phi_z = unflatten(r.doubles(p + "/solid_fraction"), z.size());
    b.msd.lag = r.doubles(p + "/msd_lag");
    b.msd.msd_large = r.doubles(p + "/msd_large");
    b.msd.msd_small = r.doubles(p + "/msd_small");
    if (b.time.empty() || b.c_l_z.size() != b.time.size() || b.phi_z.size() != b.time.size())
      throw io::SceneError(path.string() + ": " + p + "/c_l does not match its time and /free_segregation/z");
    beds.push_back(std::move(b));
  }
  return beds;
}

// The DEM's answer: per window of kWindow, the replica mean of the window-averaged profile with its
// standard error, and the segregation index of that mean; windows that at least two beds reach.
struct DemAnswer {
  std::vector<double> time;                      // window centres [s]
  std::vector<int> beds;                         // beds reaching each window
  std::vector<std::vector<double>> c, c_se;      // [window][bin]
  std::vector<double> index, index_se;           // of the mean profile; jackknife error over the beds
};

// A bed's profile averaged over its snapshots in (t0, t1]; empty when the bed does not reach t1.
std::vector<double> window_mean(const Bed& b, double t0, double t1, std::size_t nb) {
  if (b.time.back() < t1 - 1e-9) return {};
  std::vector<double> m(nb, 0.0);
  int n = 0;
  for (std::size_t t = 0; t < b.time.size(); ++t)
    if (b.time[t] > t0 + 1e-9 && b.time[t] <= t1 + 1e-9) {
      for (std::size_t k = 0; k < nb; ++k) m[k] += b.c_l_z[t][k];
      ++n;
    }
  if (n == 0) return {};
  for (double& v : m) v /= n;
  return m;
}

// Replica mean and standard error, bin by bin, of the beds' window profiles.
void replica_mean(const std::vector<std::vector<double>>& per_bed, std::vector<double>& mean, std::vector<double>& se) {
  const std::size_t nb = per_bed.front().size();
  mean.assign(nb, 0.0);
  se.assign(nb, 0.0);
  for (std::size_t k = 0; k < nb; ++k) {
    std::vector<double> v;
    for (const auto& p : per_bed) v.push_back(p[k]);
    mean[k] = mean_of(v);
    se[k] = se_of(v);
  }
}

DemAnswer dem_answer(const std::vector<Bed>& beds, std::size_t nb) {
  DemAnswer a;
  double t_end = 0.0;
  for (const Bed& b : beds) t_end = std::max(t_end, b.time.back());
  for (double t0 = 0.0; t0 + kWindow <= t_end + 1e-9; t0 += kWindow) {
    std::vector<std::vector<double>> per_bed;  // window-mean profile of each bed reaching it
    for (const Bed& b : beds) {
      auto m = window_mean(b, t0, t0 + kWindow, nb);
      if (!m.empty()) per_bed.push_back(std::move(m));
    }
    if (per_bed.size() < 2) break;
    std::vector<double> c, se;
    replica_mean(per_bed, c, se);
    // the index of the mean profile, not the mean of the beds' indices: the index grows with a
    // profile's noise (measured on the shipped beds: one bed's 1 s index is 0.012 above that of the
    // six-bed mean in the first second, 0.003 at 30 s); its error by the jackknife over the beds:
    // se^2 = (n - 1) / n sum_k (S_(-k) - mean S_(-))^2
    const double n = static_cast<double>(per_bed.size());
    std::vector<double> loo;
    for (std::size_t k = 0; k < per_bed.size(); ++k) {
      std::vector<double> m(nb, 0.0);
      for (std::size_t q = 0; q < per_bed.size(); ++q)
        if (q != k)
          for (std::size_t b = 0; b < nb; ++b) m[b] += per_bed[q][b] / (n - 1.0);
      loo.push_back(segregation_index(m.data(), static_cast<int>(nb)));
    }
    const double loo_mean = mean_of(loo);
    double jk = 0.0;
    for (double v : loo) jk += (v - loo_mean) * (v - loo_mean);
    a.time.push_back(t0 + 0.5 * kWindow);
    a.beds.push_back(static_cast<int>(per_bed.size()));
    a.index.push_back(segregation_index(c.data(), static_cast<int>(nb)));
    a.index_se.push_back(std::sqrt((n - 1.0) / n * jk));
    a.c.push_back(std::move(c));
    a.c_se.push_back(std::move(se));
  }
  return a;
}

// The continuum's prediction with one closure and one drag, binned like the DEM.
struct Prediction {
  std::string label, closure, drag;
  std::vector<double> time, index, index_sigma;
  std::vector<std::vector<double>> c, c_sigma;  // [output][bin]
  std::vector<std::string> parameters;
  double wall_seconds = 0.0;
  double profile_error = 0.0, profile_error_sigma = 0.0, index_error = 0.0, index_error_sigma = 0.0;
  // the core (bins more than kCoreMargin large diameters from floor and lid), every DEM window:
  // z = (prediction - DEM) / sqrt(band^2 + DEM standard error^2)
  double core_within_2sigma = 0.0, core_max_z = 0.0, core_rms_z = 0.0;
  double core_z_late = 0.0;  // rms z over the core in the steady window
  std::vector<double> z_score;  // [window][bin] (every bin; the core's are judged)
};

// Cell averages of a 1D field over the DEM's bins (`edges`, dem::profile_bin_edges; cells are much
// finer than bins); a cell above the last edge counts in the last bin.
std::vector<double> to_bins(const Grid& g, const std::vector<double>& f, const std::vector<double>& edges) {
  const std::size_t nb = edges.size() - 1;
  std::vector<double> out(nb, 0.0), w(nb, 0.0);
  for (int j = 0; j < g.nz; ++j) {
    const auto up = std::upper_bound(edges.begin() + 1, edges.end() - 1, g.zc(j));
    const auto b = static_cast<std::size_t>(up - (edges.begin() + 1));
    out[b] += f[static_cast<std::size_t>(j)];
    w[b] += 1.0;
  }
  for (std::size_t b = 0; b < nb; ++b) out[b] = w[b] > 0 ? out[b] / w[b] : 0.0;
  return out;
}

// What a prediction takes from the DEM besides the closure: the diffusivity (one number, or a
// measured profile D(z) with an error per point), the drag when it is measured (closures/drag.hpp),
// and the profile to start from (the DEM's at its first snapshot; empty: a uniform column at t = 0).
struct TransportInputs {
  double b_diff = 0.042, b_sigma = 0.0;                 // D = b gammadot d_bar^2 when D_z is empty
  std::vector<double> D_z_at, D_z, D_z_sigma;          // [m], [m^2/s]
  std::string D_source = "free-segregation beds";
  const io::DragFile* drag = nullptr;                   // Drag::measured
  std::vector<double> initial_bins;                     // c_l per DEM bin at t_initial
  double t_initial = 0.0;
};

Prediction predict(const Setting& st, double c_mean, const closures::Closure& closure, const std::vector<double>& cov,
                   Drag drag, const TransportInputs& tp, double t_end) {
  FlowSpec f;
  f.kinematics = Kinematics::shear_layer;
  f.terms = {Term::segregation, Term::diffusion};
  f.nz = 160;
  f.depth = st.height;
  f.shear_rate = st.shear_rate;
  f.d_l = st.d_l;
  f.size_ratio = st.R;
  f.c_mean = c_mean;
  f.drag = drag;
  f.density = st.density;
  f.top_pressure = st.P_wall;
  f.diffusion_from_shear = true;
  f.diffusion_coefficient = tp.b_diff;
  f.D_z_at = tp.D_z_at;
  f.D_z = tp.D_z;
  if (drag == Drag::measured) {
    if (!tp.drag) throw std::logic_error("segregate: the measured drag needs its drag file");
    f.measured_drag = tp.drag->closure;
  }
  // the parameters whose errors make the band: the closure's, the drag's (measured), D's
  ParameterSet P;
  const auto fitted = closure.parameters();
  const std::size_t nc = cov.empty() ? 0 : fitted.size();
  {
    std::vector<std::string> names;
    std::vector<double> values;
    for (std::size_t i = 0; i < nc; ++i) {
      names.push_back(fitted[i].first);
      values.push_back(fitted[i].second);
    }
    P.add_correlated(names, values, cov);
  }
  const std::size_t nd = drag == Drag::measured ? f.measured_drag.coefficients.size() : 0;
  if (nd) {
    std::vector<std::string> names;
    for (closures::DragTerm t : f.measured_drag.terms) names.push_back(std::string("c_d[") + closures::drag_term_name(t) + "]");
    P.add_correlated(names, f.measured_drag.coefficients, f.measured_drag.covariance);
  }
  const std::size_t nD = tp.D_z.empty() ? 1 : tp.D_z.size();
  if (tp.D_z.empty()) {
    P.add_independent("diffusion_coefficient", tp.b_diff, tp.b_sigma);
  } else {
    for (std::size_t k = 0; k < nD; ++k) P.add_independent("D(z=" + std::to_string(tp.D_z_at[k]) + ")", tp.D_z[k], tp.D_z_sigma[k]);
  }
  const OperatorFactory factory = [f, closure, nc, nd, nD](const std::vector<double>& v) {
    FlowSpec g = f;
    const closures::Closure cl = nc ? closure.with_parameters(std::vector<double>(v.begin(), v.begin() + static_cast<long>(nc))) : closure;
    for (std::size_t k = 0; k < nd; ++k) g.measured_drag.coefficients[k] = v[nc + k];
    if (g.D_z.empty()) g.diffusion_coefficient = v[nc + nd];
    else for (std::size_t k = 0; k < nD; ++k) g.D_z[k] = v[nc + nd + k];
    return Operator(build_physics(g, cl), cl, Reconstruction::vanleer);
  };
  const Operator m = factory(P.values);
  const ParameterPerturbations pert(factory, P);
  Numerics num;
  RunPlan plan;
  // model time tau = t - t_initial; outputs at the DEM windows' ends t = kWindow, 2 kWindow, ...
  for (double t = kWindow; t <= t_end + 1e-9; t += kWindow) plan.output_times.push_back(t - tp.t_initial);
  plan.sensitivities = &pert;
  const Grid& grid = m.physics().grid;
  const std::vector<double> edges = dem::profile_bin_edges(st.bin, st.height);
  std::vector<double> c0 = initial_field(m.physics(), InitialState::uniform, c_mean);
  if (!tp.initial_bins.empty()) {
    // the DEM's bins onto the cells, scaled to the column's mean (the bins' mean differs from the
    // bed's volume share by the wall layers' lower solid fraction)
    double mean = 0.0;
    for (int j = 0; j < grid.nz; ++j) {
      const auto up = std::upper_bound(edges.begin() + 1, edges.end() - 1, grid.zc(j));
      c0[static_cast<std::size_t>(j)] = tp.initial_bins[static_cast<std::size_t>(up - (edges.begin() + 1))];
      mean += c0[static_cast<std::size_t>(j)] / grid.nz;
    }
    for (double& c : c0) c = std::clamp(c * c_mean / mean, 0.0, 1.0);
  }
  const Trajectory tr = integrate(m, num, c0, plan);
  Prediction p;
  p.closure = closure.name();
  p.drag = drag == Drag::lueptow ? "lueptow" : drag == Drag::measured ? "measured" : "mu_I";
  p.label = p.closure + " + " + p.drag;
  p.parameters = P.names;
  p.wall_seconds = tr.wall_seconds;
  for (std::size_t t = 0; t < tr.fields.size(); ++t) {
    p.time.push_back(tr.times[t] + tp.t_initial);
    p.c.push_back(to_bins(grid, tr.fields[t], edges));
    // the band of the binned profile: sensitivities binned the same way (binning is linear)
    std::vector<std::vector<double>> sb;
    for (const auto& sv : tr.sensitivities[t]) sb.push_back(to_bins(grid, sv, edges));
    p.c_sigma.push_back(standard_deviation(sb, P));
    const auto idx = [&](const std::vector<double>& c) { return segregation_index(c.data(), static_cast<int>(c.size())); };
    p.index.push_back(idx(p.c.back()));
    p.index_sigma.push_back(standard_deviation(output_gradient(idx, p.c.back(), sb), P));
  }
  return p;
}

// A prediction's value at DEM window w (centre (w + 1/2) kWindow): the mean of its outputs at the
// window's two ends, t = w kWindow and (w + 1) kWindow (outputs are at t = 0, kWindow, 2 kWindow, ...).
double at_window(const std::vector<double>& series, std::size_t w) {
  return 0.5 * (series[std::min(w, series.size() - 1)] + series[std::min(w + 1, series.size() - 1)]);
}

}  // namespace

int run_free_segregation_test(const SegregateRequest& q, const ProgressHook& progress) {
  const std::vector<std::string>& inputs = q.inputs;
  const std::string& closure_file = q.closure_file;
  std::string out_dir = q.out_dir;
  if (inputs.empty()) throw io::SceneError("segflow segregate: give the DEM runs (dem_run.h5) or a dem_profiles.h5");
  if (out_dir.empty()) out_dir = "results/free_segregation";
  Setting st;
  std::vector<Bed> beds;
  std::vector<double> z;
  const bool reduced = inputs.size() == 1 && io::H5Reader(inputs[0]).exists("/free_segregation");
  if (reduced) {
    beds = read_beds(inputs[0], st, z);
  } else {
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      beds.push_back(reduce_run(inputs[k], st, k == 0));
      if (progress) progress("reducing DEM runs", static_cast<double>(k + 1) / static_cast<double>(inputs.size()), inputs[k], false);
    }
    if (progress) progress("reducing DEM runs", 1.0, std::to_string(inputs.size()) + " beds", true);
    const std::vector<double> edges = dem::profile_bin_edges(st.bin, st.height);  // as the beds were binned
    for (std::size_t b = 0; b + 1 < edges.size(); ++b) z.push_back(0.5 * (edges[b] + edges[b + 1]));
  }
  if (beds.size() < 2) throw io::SceneError("segflow segregate: the replicas' scatter needs at least two beds");
  const io::ClosureFile cf = io::read_closure_file(closure_file);
  if (cf.size_ratio && std::fabs(*cf.size_ratio - st.R) > 1e-9)
    throw io::SceneError(closure_file + ": size_ratio = " + std::to_string(*cf.size_ratio) + ", but the DEM runs have R = " +
                         std::to_string(st.R));

  const std::size_t nb = z.size();
  const DemAnswer dem = dem_answer(beds, nb);
  if (dem.time.empty()) throw io::SceneError("segflow segregate: fewer than two beds cover the first window");
  // The steady window: the last third of what at least two beds reach (the MSD's rule too).
  const double t_last = dem.time.back() + 0.5 * kWindow;
  const double steady_from = t_last * 2.0 / 3.0;
  std::vector<double> c_mean_v, D_v, Dl_v, Ds_v;
  for (const Bed& b : beds) {
    c_mean_v.push_back(b.c_l);
    D_v.push_back(b.D_all);
    Dl_v.push_back(b.D_large);
    Ds_v.push_back(b.D_small);
  }
  const double c_mean = mean_of(c_mean_v);
  FlowSpec mixture;
  mixture.d_l = st.d_l;
  mixture.size_ratio = st.R;
  mixture.c_mean = c_mean;
  const double d_bar = mean_diameter(mixture);  // the continuum's, so b_diff gives back the DEM's D
  const double D = mean_of(D_v), D_se = se_of(D_v);
  const double b_diff = D / (st.shear_rate * d_bar * d_bar), b_sigma = D_se / (st.shear_rate * d_bar * d_bar);

  // steady DEM profile: replica means of the window profiles in [steady_from, t_last]
  std::vector<double> steady_c, steady_se;
  {
    std::vector<std::vector<double>> per_bed;
    for (const Bed& b : beds) {
      auto m = window_mean(b, steady_from, t_last, nb);
      if (!m.empty()) per_bed.push_back(std::move(m));
    }
    if (per_bed.size() < 2) throw std::logic_error("segregate: fewer than two beds in the steady window");
    replica_mean(per_bed, steady_c, steady_se);
  }

  std::printf("segflow segregate: %zu beds, R = %.3g, gammadot = %.3g 1/s, depth %.4g m (%zu bins of %.3g m), c_l = %.4f\n",
              beds.size(), st.R, st.shear_rate, st.height, nb, st.bin, c_mean);
  std::printf("  DEM diffusivity (MSD in z, lags %.1f-%.1f s, last third of each run): D = %.3e +- %.1e m^2/s "
              "(large %.3e, small %.3e), i.e. D / (gammadot d_bar^2) = %.4f +- %.4f (model: 0.042)\n",
              kTauMin, kTauMax, D, D_se, mean_of(Dl_v), mean_of(Ds_v), b_diff, b_sigma);
  std::printf("  DEM segregation index: %.3f +- %.3f in the first second, %.3f +- %.3f at %.0f s; steady window %.0f-%.0f s\n",
              dem.index.front(), dem.index_se.front(), dem.index.back(), dem.index_se.back(), dem.time.back(), steady_from,
              t_last);

  // every closure the file has (tanh, linear, quadratic with their covariances) and the two
  // parameter-free pressure partitions, each with the Lueptow and the mu(I) drag
  std::vector<std::pair<closures::Closure, std::vector<double>>> closures_used;
  for (closures::Model mdl : {closures::Model::tanh, closures::Model::linear, closures::Model::quadratic}) {
    const auto it = cf.closures.find(mdl);
    if (it == cf.closures.end()) continue;
    const auto cv = cf.covariance.find(mdl);
    closures_used.emplace_back(it->second, cv == cf.covariance.end() ? std::vector<double>{} : cv->second);
  }
  closures_used.emplace_back(closures::Closure::size_weighted(st.R), std::vector<double>{});
  closures_used.emplace_back(closures::Closure::volume_weighted(st.R), std::vector<double>{});
  // the transport the predictions take: D (the beds' own, or the drive runs' D(z)), the measured
  // drag when given, and the DEM's profile at its first snapshot to start from
  TransportInputs tp;
  tp.b_diff = b_diff;
  tp.b_sigma = b_sigma;
  if (!q.transport_file.empty()) {
    const calibrate::DiffusivityAt d = calibrate::measured_diffusivity(q.transport_file, c_mean, st.shear_rate);
    tp.D_z_at = d.z;
    tp.D_z = d.D;
    tp.D_z_sigma = d.D_se;
    tp.D_source = d.description;
    std::printf("  diffusivity for the predictions: %s\n    D(z) =", d.description.c_str());
    for (std::size_t k = 0; k < d.z.size(); ++k) std::printf(" %.2f(%.2f)", d.D[k] * 1e6, d.D_se[k] * 1e6);
    std::printf(" x 1e-6 m^2/s at z = %.1f ... %.1f mm\n", d.z.front() * 1e3, d.z.back() * 1e3);
  }
  std::optional<io::DragFile> drag_file;
  if (!q.drag_file.empty()) {
    drag_file = io::read_drag_file(q.drag_file);
    if (std::fabs(drag_file->size_ratio - st.R) > 1e-9)
      throw io::SceneError(q.drag_file + ": size_ratio = " + std::to_string(drag_file->size_ratio) +
                           ", but the DEM runs have R = " + std::to_string(st.R));
    tp.drag = &*drag_file;
  }
  if (!q.uniform_start) {
    std::vector<std::vector<double>> first;
    for (const Bed& b : beds) first.push_back(b.c_l_z.front());
    std::vector<double> se;
    replica_mean(first, tp.initial_bins, se);
    tp.t_initial = beds.front().time.front();
    std::printf("  predictions start from the beds' mean profile at t = %.2f s (index %.3f)\n", tp.t_initial,
                segregation_index(tp.initial_bins.data(), static_cast<int>(nb)));
  }
  std::vector<Drag> drags = {Drag::lueptow, Drag::mu_I};
  if (tp.drag) drags.push_back(Drag::measured);
  std::vector<Prediction> preds;
  {
    std::size_t done = 0;
    for (Drag drag : drags)
      for (const auto& [cl, cov] : closures_used) {
        preds.push_back(predict(st, c_mean, cl, cov, drag, tp, t_last));
        if (progress)
          progress("continuum predictions", static_cast<double>(++done) / static_cast<double>(drags.size() * closures_used.size()),
                   preds.back().label, false);
      }
    if (progress) progress("continuum predictions", 1.0, std::to_string(preds.size()) + " predictions", true);
  }

  // Errors against the DEM: the rms over bins of the steady profile's difference, and the rms over
  // windows of the index's difference; their uncertainty by the delta method from the DEM's
  // standard errors and the prediction's band together.
  for (Prediction& p : preds) {
    std::vector<double> pc(nb, 0.0), ps(nb, 0.0);
    int n = 0;
    for (std::size_t t = 0; t < p.time.size(); ++t)
      if (p.time[t] > steady_from + 1e-9 && p.time[t] <= t_last + 1e-9) {
        for (std::size_t k = 0; k < nb; ++k) {
          pc[k] += p.c[t][k];
          ps[k] += p.c_sigma[t][k];
        }
        ++n;
      }
    for (std::size_t k = 0; k < nb; ++k) {
      pc[k] /= std::max(n, 1);
      ps[k] /= std::max(n, 1);
    }
    double e2 = 0.0;
    for (std::size_t k = 0; k < nb; ++k) e2 += (pc[k] - steady_c[k]) * (pc[k] - steady_c[k]);
    p.profile_error = std::sqrt(e2 / static_cast<double>(nb));
    double v = 0.0;
    for (std::size_t k = 0; k < nb; ++k) {
      const double g = (pc[k] - steady_c[k]) / (static_cast<double>(nb) * std::max(p.profile_error, 1e-300));
      v += g * g * (steady_se[k] * steady_se[k] + ps[k] * ps[k]);
    }
    p.profile_error_sigma = std::sqrt(v);
    std::vector<double> diffs, var;
    for (std::size_t w = 0; w < dem.time.size(); ++w) {
      const double psig = at_window(p.index_sigma, w);
      diffs.push_back(at_window(p.index, w) - dem.index[w]);
      var.push_back(psig * psig + dem.index_se[w] * dem.index_se[w]);
    }
    const double nw = static_cast<double>(diffs.size());
    double i2 = 0.0;
    for (double d : diffs) i2 += d * d;
    p.index_error = std::sqrt(i2 / nw);
    double g2 = 0.0;
    for (std::size_t w = 0; w < diffs.size(); ++w) {
      const double g = diffs[w] / (nw * std::max(p.index_error, 1e-300));
      g2 += g * g * var[w];
    }
    p.index_error_sigma = std::sqrt(g2);
    double within = 0.0, count = 0.0, z2 = 0.0, zmax = 0.0, late2 = 0.0, late_n = 0.0;
    p.z_score.assign(dem.time.size() * nb, 0.0);
    for (std::size_t w = 0; w < dem.time.size(); ++w)
      for (std::size_t k = 0; k < nb; ++k) {
        std::vector<double> pc_k, ps_k;
        for (const auto& row : p.c) pc_k.push_back(row[k]);
        for (const auto& row : p.c_sigma) ps_k.push_back(row[k]);
        const double sig = std::hypot(at_window(ps_k, w), dem.c_se[w][k]);
        const double zz = (at_window(pc_k, w) - dem.c[w][k]) / std::max(sig, 1e-300);
        p.z_score[w * nb + k] = zz;
        if (z[k] < kCoreMargin * st.d_l || z[k] > st.height - kCoreMargin * st.d_l) continue;
        within += std::fabs(zz) <= 2.0 ? 1.0 : 0.0;
        count += 1.0;
        z2 += zz * zz;
        zmax = std::max(zmax, std::fabs(zz));
        if (dem.time[w] > steady_from) {
          late2 += zz * zz;
          late_n += 1.0;
        }
      }
    p.core_within_2sigma = count > 0.0 ? within / count : 0.0;
    p.core_max_z = zmax;
    p.core_rms_z = count > 0.0 ? std::sqrt(z2 / count) : 0.0;
    p.core_z_late = late_n > 0.0 ? std::sqrt(late2 / late_n) : 0.0;
  }
  std::vector<std::size_t> order(preds.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return preds[a].profile_error < preds[b].profile_error; });

  double dem_wall = 0.0;
  for (const Bed& b : beds) dem_wall += b.wall_seconds;
  std::printf("\n  %-22s %-22s %-22s %-12s %-26s %s\n", "closure + drag", "steady profile rms", "index rms over time",
              "S at end", "core: |z|<=2, rms z, late", "wall/s");
  std::ostringstream csv;
  csv.precision(8);
  csv << "rank,closure,drag,profile_rms_error,profile_rms_error_sigma,index_rms_error,index_rms_error_sigma,"
         "index_final,index_final_sigma,core_within_2sigma,core_rms_z,core_max_z,core_rms_z_steady,wall_seconds\n";
  for (std::size_t r = 0; r < order.size(); ++r) {
    const Prediction& p = preds[order[r]];
    std::printf("  %-22s %.4f +- %-13.4f %.4f +- %-13.4f %.3f+-%.3f  %5.1f %%, %5.2f, %5.2f        %.3f\n", p.label.c_str(),
                p.profile_error, p.profile_error_sigma, p.index_error, p.index_error_sigma, p.index.back(),
                p.index_sigma.back(), 100.0 * p.core_within_2sigma, p.core_rms_z, p.core_z_late, p.wall_seconds);
    csv << r + 1 << "," << p.closure << "," << p.drag << "," << p.profile_error << "," << p.profile_error_sigma << ","
        << p.index_error << "," << p.index_error_sigma << "," << p.index.back() << "," << p.index_sigma.back() << ","
        << p.core_within_2sigma << "," << p.core_rms_z << "," << p.core_max_z << "," << p.core_z_late << ","
        << p.wall_seconds << "\n";
  }
  // where the best prediction misses: its signed z-score averaged over time per bin, and over the
  // core's bins per stretch of time (the pattern says whether depth, time or the walls carry it)
  {
    std::size_t best = order.front();
    for (std::size_t r : order)
      if (preds[r].drag == "measured") {
        best = r;
        break;
      }
    const Prediction& p = preds[best];
    std::printf("\n  where %s misses (signed z = (prediction - DEM) / combined sigma):\n    by depth, mean over "
                "windows:", p.label.c_str());
    for (std::size_t k = 0; k < nb; ++k) {
      double m = 0.0;
      for (std::size_t w = 0; w < dem.time.size(); ++w) m += p.z_score[w * nb + k] / static_cast<double>(dem.time.size());
      std::printf(" %.0f mm: %+.1f%s", z[k] * 1e3, m, k + 1 < nb ? "," : "\n");
    }
    std::printf("    in time, mean over the core's bins:");
    const std::size_t stretch = std::max<std::size_t>(1, dem.time.size() / 8);
    for (std::size_t w0 = 0; w0 < dem.time.size(); w0 += stretch) {
      double m = 0.0, n = 0.0;
      for (std::size_t w = w0; w < std::min(dem.time.size(), w0 + stretch); ++w)
        for (std::size_t k = 0; k < nb; ++k)
          if (z[k] >= kCoreMargin * st.d_l && z[k] <= st.height - kCoreMargin * st.d_l) {
            m += p.z_score[w * nb + k];
            n += 1.0;
          }
      std::printf(" %.0f-%.0f s: %+.1f", dem.time[w0] - 0.5 * kWindow,
                  dem.time[std::min(dem.time.size(), w0 + stretch) - 1] + 0.5 * kWindow, n > 0.0 ? m / n : 0.0);
    }
    std::printf("\n");
  }
  std::printf("  DEM: S = %.3f +- %.3f at the end; the beds' steady profile has a mean standard error of %.4f per bin\n",
              dem.index.back(), dem.index_se.back(), mean_of(steady_se));
  std::printf("  cost: DEM %.0f s of wall time for %zu beds (one core each); each prediction ~%.2f s\n", dem_wall,
              beds.size(), preds.empty() ? 0.0 : preds[0].wall_seconds);

  const fs::path dir(out_dir);
  fs::create_directories(dir);
  if (!reduced) write_beds(dir / "dem_profiles.h5", st, beds, z);
  {
    io::H5Writer w(dir / "comparison.h5");
    io::write_provenance(w, st.scene, command_line());
    w.write("/dem/z", z, "m");
    w.write("/dem/time", dem.time, "s");
    w.write("/dem/c_l", flatten(dem.c), "1", {dem.time.size(), nb});
    w.write("/dem/c_l_se", flatten(dem.c_se), "1", {dem.time.size(), nb});
    w.write("/dem/index", dem.index, "1");
    w.write("/dem/index_se", dem.index_se, "1");
    std::vector<std::int64_t> nbeds(dem.beds.begin(), dem.beds.end());
    w.write("/dem/beds", nbeds, "1");
    w.write("/dem/steady_c_l", steady_c, "1");
    w.write("/dem/steady_c_l_se", steady_se, "1");
    w.attribute("/dem", "steady_from", steady_from);
    w.attribute("/dem", "steady_to", t_last);
    w.attribute("/dem", "window", kWindow);
    w.attribute("/dem", "D", D);
    w.attribute("/dem", "D_se", D_se);
    w.attribute("/dem", "D_over_gammadot_dbar2", b_diff);
    w.attribute("/dem", "D_over_gammadot_dbar2_se", b_sigma);
    w.attribute("/dem", "c_l", c_mean);
    w.attribute("/dem", "wall_seconds", dem_wall);
    w.attribute("/dem", "start", std::string(q.uniform_start ? "uniform column at t = 0" : "the beds' mean profile at their first snapshot"));
    w.attribute("/dem", "diffusivity_source", tp.D_source);
    w.attribute("/dem", "core_margin_d_l", kCoreMargin);
    w.attribute("/dem", "error_definition",
                std::string("standard error of the mean over the independent beds (replicas), per 1 s window"));
    for (std::size_t r = 0; r < order.size(); ++r) {
      const Prediction& p = preds[order[r]];
      const std::string g = "/predictions/" + p.closure + "_" + p.drag;
      w.write(g + "/time", p.time, "s");
      w.write(g + "/c_l", flatten(p.c), "1", {p.time.size(), nb});
      w.write(g + "/c_l_sigma", flatten(p.c_sigma), "1", {p.time.size(), nb});
      w.write(g + "/index", p.index, "1");
      w.write(g + "/index_sigma", p.index_sigma, "1");
      w.write(g + "/z_score", p.z_score, "1", {dem.time.size(), nb});
      w.write(g + "/parameters", p.parameters);
      w.attribute(g, "rank", static_cast<std::int64_t>(r + 1));
      w.attribute(g, "label", p.label);
      w.attribute(g, "profile_rms_error", p.profile_error);
      w.attribute(g, "profile_rms_error_sigma", p.profile_error_sigma);
      w.attribute(g, "index_rms_error", p.index_error);
      w.attribute(g, "index_rms_error_sigma", p.index_error_sigma);
      w.attribute(g, "wall_seconds", p.wall_seconds);
      w.attribute(g, "core_within_2sigma", p.core_within_2sigma);
      w.attribute(g, "core_rms_z", p.core_rms_z);
      w.attribute(g, "core_max_z", p.core_max_z);
      w.attribute(g, "core_rms_z_steady", p.core_z_late);
    }
    w.commit();
  }
  io::write_text_atomic(dir / "comparison.csv", csv.str());
  std::printf("\nresults: %s\n", dir.string().c_str());
  if (!reduced) std::printf("         dem_profiles.h5 (the beds reduced: c_l(z, t), MSD; rerun from it)\n");
  std::printf("         comparison.h5, comparison.csv\n");
  return 0;
}


}  // namespace segflow::validate
