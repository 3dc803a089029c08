#include "report/inputs.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <set>
#include <stdexcept>
#include <toml++/toml.h>

#include "io/h5.hpp"

namespace fs = std::filesystem;

namespace segflow::report {

double scene_size_ratio(const std::string& scene_text) {
  try {
    const toml::table t = toml::parse(scene_text);
    return t["mixture"]["size_ratio"].value<double>().value_or(0.0);
  } catch (const std::exception&) {
    return 0.0;
  }
}

namespace {

std::string attr_or(const io::H5Reader& r, const std::string& obj, const std::string& name) {
  return r.has_attribute(obj, name) ? r.attribute_string(obj, name) : std::string();
}

Provenance provenance_of(const io::H5Reader& r, const std::string& file, const std::string& kind) {
  Provenance p;
  p.file = file;
  p.kind = kind;
  p.version = attr_or(r, "/", "segflow_version");
  p.git_revision = attr_or(r, "/", "git_revision");
  p.created = attr_or(r, "/", "created_utc");
  p.command = attr_or(r, "/", "command");
  p.scene = attr_or(r, "/", "scene");
  return p;
}

// Every listed dataset has the same length as the first, or the file is partial.
template <class... V>
void require_same_length(const std::string& file, const std::string& what, std::size_t n, const V&... v) {
  if (((v.size() != n) || ...)) throw io::H5Error(file + ": the " + what + " datasets differ in length (a partial file?)");
}

Calibration read_calibration(const io::H5Reader& r, const std::string& file) {
  Calibration c;
  c.file = file;
  c.c_l = r.doubles("/points/c_l");
  c.size_ratio = r.doubles("/points/size_ratio");
  c.F_l = r.doubles("/points/F_hat_l");
  c.sigma_l = r.doubles("/points/sigma_l");
  c.F_s = r.doubles("/points/F_hat_s");
  c.sigma_s = r.doubles("/points/sigma_s");
  c.block_l = r.doubles("/points/block_std_l");
  c.wall_seconds = r.doubles("/points/wall_seconds");
  c.quality_ok = r.integers("/points/quality_ok");
  require_same_length(file, "/points", c.c_l.size(), c.size_ratio, c.F_l, c.sigma_l, c.F_s, c.sigma_s, c.block_l,
                      c.wall_seconds, c.quality_ok);
  if (r.exists("/points/sigma_replica_l")) {
    c.sigma_autocorr_l = r.doubles("/points/sigma_autocorr_l");
    c.sigma_replica_l = r.doubles("/points/sigma_replica_l");
    c.replicas = r.integers("/points/replicas");
    c.replicas_used = r.integers("/points/replicas_used");
    require_same_length(file, "/points", c.c_l.size(), c.sigma_autocorr_l, c.sigma_replica_l, c.replicas, c.replicas_used);
  }
  if (r.exists("/points/sigma_pooled_l")) {
    c.sigma_pooled_l = r.doubles("/points/sigma_pooled_l");
    require_same_length(file, "/points", c.c_l.size(), c.sigma_pooled_l);
  }
  if (r.exists("/coverage"))
    for (const std::string& rg : r.children("/coverage")) {
      const std::string g = "/coverage/" + rg;
      if (rg.size() < 2 || rg[0] != 'R' || !r.exists(g + "/mean_z2_l")) continue;
      Calibration::HeldOut h;
      h.R = std::strtod(rg.c_str() + 1, nullptr);
      h.c_l = r.doubles(g + "/c_l");
      h.beds = r.integers(g + "/beds");
      h.mean_z2 = r.doubles(g + "/mean_z2_l");
      h.lo = r.doubles(g + "/range_lo");
      h.hi = r.doubles(g + "/range_hi");
      require_same_length(file, g, h.c_l.size(), h.beds, h.mean_z2, h.lo, h.hi);
      h.monte_carlo_range = r.has_attribute(g, "definition") &&
                            r.attribute_string(g, "definition").find("Monte Carlo") != std::string::npos;
      c.held_out.push_back(std::move(h));
    }
  if (!r.exists("/fits")) return c;
  for (const std::string& rg : r.children("/fits")) {
    if (rg.size() < 2 || rg[0] != 'R') continue;
    const double R = std::strtod(rg.c_str() + 1, nullptr);
    for (const std::string& name : r.children("/fits/" + rg)) {
      const auto us = name.rfind('_');
      if (us == std::string::npos) continue;
      Calibration::Fit f;
      f.R = R;
      f.group = "/fits/" + rg + "/" + name;
      f.model = name.substr(0, us);
      f.species = name.substr(us + 1);
      if (f.model == "tanh") f.names = {"F_l0", "F_s0"};
      else if (f.model == "linear") f.names = {"B"};
      else if (f.model == "quadratic") f.names = {"a", "b"};
      else continue;
      for (const std::string& p : f.names) {
        f.values.push_back(r.attribute_double(f.group, p));
        f.errors.push_back(r.attribute_double(f.group, p + "_error"));
      }
      if (r.exists(f.group + "/covariance")) f.covariance = r.doubles(f.group + "/covariance");
      if (f.covariance.size() != f.names.size() * f.names.size()) f.covariance.clear();
      f.reduced_chi2 = r.attribute_double(f.group, "reduced_chi2");
      f.points = r.attribute_int(f.group, "points");
      c.fits.push_back(std::move(f));
    }
  }
  return c;
}

Fields read_fields(const io::H5Reader& r, const std::string& file) {
  Fields f;
  f.file = file;
  f.closure = r.attribute_string("/closure", "model");
  f.size_ratio = scene_size_ratio(attr_or(r, "/", "scene"));
  std::vector<std::size_t> dims;
  f.c = r.doubles("/fields/c", &dims);
  if (dims.size() != 3) throw io::H5Error(file + ": /fields/c is not [time][x][z]");
  f.nt = dims[0];
  f.nx = dims[1];
  f.nz = dims[2];
  f.time = r.doubles("/fields/time");
  f.x = r.doubles("/grid/x");
  f.z = r.doubles("/grid/z");
  if (f.time.size() != f.nt || f.x.size() != f.nx || f.z.size() != f.nz || f.nt == 0)
    throw io::H5Error(file + ": /fields/c does not match /fields/time, /grid/x, /grid/z (a partial file?)");
  if (r.exists("/fields/active")) {
    f.active = r.integers("/fields/active");
    if (f.active.size() != f.nx * f.nz) throw io::H5Error(file + ": /fields/active does not match /grid/x, /grid/z");
  }
  f.series_time = r.doubles("/series/time");
  f.segregation_index = r.doubles("/series/segregation_index");
  require_same_length(file, "/series", f.series_time.size(), f.segregation_index);
  f.wall_seconds = r.attribute_double("/solver", "wall_seconds");
  f.mass_drift = r.attribute_double("/solver", "mass_drift");
  if (r.has_attribute("/solver", "flux_imbalance")) f.flux_imbalance = r.attribute_double("/solver", "flux_imbalance");
  // files written before closed_domain was recorded: an open domain is one with a boundary flux
  f.open_domain = r.has_attribute("/solver", "closed_domain") ? r.attribute_int("/solver", "closed_domain") == 0
                                                               : f.flux_imbalance > 0.0;
  f.steps = r.attribute_int("/solver", "steps");
  f.rhs_evals = r.attribute_int("/solver", "rhs_evals_implicit") + r.attribute_int("/solver", "rhs_evals_explicit");
  f.steady = r.attribute_int("/solver", "steady");
  if (r.exists("/bands/sigma")) {
    f.band_sigma = r.doubles("/bands/sigma");
    f.index_sigma = r.doubles("/series/segregation_index_sigma");
    if (f.band_sigma.size() != f.c.size()) throw io::H5Error(file + ": /bands/sigma does not match /fields/c");
    require_same_length(file, "/series", f.series_time.size(), f.index_sigma);
    f.band_parameters = r.strings("/bands/parameters");
    const auto grad = r.doubles("/bands/index_gradient"), cov = r.doubles("/bands/covariance");
    const std::size_t m = f.band_parameters.size();
    if (grad.size() != m || cov.size() != m * m) throw io::H5Error(file + ": /bands/index_gradient or /bands/covariance has the wrong size");
    for (std::size_t i = 0; i < m; ++i) f.index_contribution.push_back(std::sqrt(std::max(cov[i * m + i], 0.0)) * std::fabs(grad[i]));
  }
  return f;
}

FreeSegregation read_free_segregation(const io::H5Reader& r, const std::string& file) {
  FreeSegregation f;
  f.file = file;
  f.z = r.doubles("/dem/z");
  f.time = r.doubles("/dem/time");
  f.c = r.doubles("/dem/c_l");
  f.c_se = r.doubles("/dem/c_l_se");
  f.index = r.doubles("/dem/index");
  f.index_se = r.doubles("/dem/index_se");
  f.steady_c = r.doubles("/dem/steady_c_l");
  f.steady_se = r.doubles("/dem/steady_c_l_se");
  if (f.c.size() != f.time.size() * f.z.size() || f.c_se.size() != f.c.size() || f.steady_c.size() != f.z.size() ||
      f.steady_se.size() != f.z.size())
    throw io::H5Error(file + ": /dem arrays do not match /dem/time and /dem/z");
  require_same_length(file, "/dem/index", f.time.size(), f.index);
  require_same_length(file, "/dem/index_se", f.time.size(), f.index_se);
  f.steady_from = r.attribute_double("/dem", "steady_from");
  f.steady_to = r.attribute_double("/dem", "steady_to");
  f.D = r.attribute_double("/dem", "D");
  f.D_se = r.attribute_double("/dem", "D_se");
  f.b = r.attribute_double("/dem", "D_over_gammadot_dbar2");
  f.b_se = r.attribute_double("/dem", "D_over_gammadot_dbar2_se");
  f.dem_wall = r.attribute_double("/dem", "wall_seconds");
  f.c_l = r.attribute_double("/dem", "c_l");
  if (r.has_attribute("/dem", "diffusivity_source")) f.diffusivity_source = r.attribute_string("/dem", "diffusivity_source");
  for (const std::string& name : r.children("/predictions")) {
    const std::string g = "/predictions/" + name;
    FreeSegregation::Prediction p;
    p.name = name;
    p.label = r.attribute_string(g, "label");
    p.rank = r.attribute_int(g, "rank");
    p.time = r.doubles(g + "/time");
    p.c = r.doubles(g + "/c_l");
    p.c_sigma = r.doubles(g + "/c_l_sigma");
    p.index = r.doubles(g + "/index");
    p.index_sigma = r.doubles(g + "/index_sigma");
    if (p.c.size() != p.time.size() * f.z.size() || p.c_sigma.size() != p.c.size())
      throw io::H5Error(file + ": " + g + "/c_l does not match its time and /dem/z");
    require_same_length(file, g + "/index", p.time.size(), p.index);
    require_same_length(file, g + "/index_sigma", p.time.size(), p.index_sigma);
    p.profile_error = r.attribute_double(g, "profile_rms_error");
    p.profile_error_sigma = r.attribute_double(g, "profile_rms_error_sigma");
    p.index_error = r.attribute_double(g, "index_rms_error");
    p.index_error_sigma = r.attribute_double(g, "index_rms_error_sigma");
    p.wall_seconds = r.attribute_double(g, "wall_seconds");
    f.predictions.push_back(std::move(p));
  }
  std::sort(f.predictions.begin(), f.predictions.end(), [](const auto& a, const auto& b) { return a.rank < b.rank; });
  return f;
}

BenchTable read_bench(const io::H5Reader& r, const std::string& file) {
  BenchTable b;
  b.file = file;
  b.scene = r.strings("/table/scene");
  b.integrator = r.strings("/table/integrator");
  b.reconstruction = r.strings("/table/reconstruction");
  b.error_norm = r.exists("/table/error_norm") ? r.strings("/table/error_norm")
                                               : std::vector<std::string>(b.scene.size(), "");
  b.cells_x = r.integers("/table/cells_x");
  b.cells_z = r.integers("/table/cells_z");
  b.steps = r.integers("/table/steps");
  b.pareto = r.integers("/table/pareto");
  b.rtol = r.doubles("/table/rtol");
  b.error = r.doubles("/table/error");
  b.seconds = r.doubles("/table/seconds");
  require_same_length(file, "/table", b.scene.size(), b.integrator, b.reconstruction, b.error_norm, b.cells_x,
                      b.cells_z, b.steps, b.pareto, b.rtol, b.error, b.seconds);
  return b;
}

DemRun read_dem_run(const io::H5Reader& r, const std::string& file) {
  DemRun d;
  d.file = file;
  d.c_l = r.attribute_double("/results", "c_l");
  d.F_l = r.attribute_double("/results", "F_hat_l");
  d.F_l_se = r.attribute_double("/results", "F_hat_l_se");
  d.F_s = r.attribute_double("/results", "F_hat_s");
  d.F_s_se = r.attribute_double("/results", "F_hat_s_se");
  d.wall_seconds = r.attribute_double("/results", "wall_seconds");
  d.quality_ok = r.has_attribute("/quality", "all_ok") && r.attribute_int("/quality", "all_ok") != 0;
  return d;
}

Study read_study(const io::H5Reader& r, const std::string& file) {
  Study st;
  st.file = file;
  st.kind = r.attribute_string("/study", "kind");
  st.dimension = r.strings("/study/dimension");
  st.setting = r.strings("/study/setting");
  st.value = r.doubles("/study/value");
  st.F = r.doubles("/study/F_hat_l");
  st.sigma = r.doubles("/study/sigma_l");
  st.bias = r.doubles("/study/bias");
  st.bias_error = r.doubles("/study/bias_error");
  st.wall_seconds = r.doubles("/study/wall_seconds");
  st.inertial_number = r.doubles("/study/inertial_number");
  st.reference = r.integers("/study/reference");
  st.quality_ok = r.integers("/study/quality_ok");
  st.failed = r.integers("/study/failed");
  require_same_length(file, "/study", st.dimension.size(), st.setting, st.value, st.F, st.sigma, st.bias, st.bias_error,
                      st.wall_seconds, st.inertial_number, st.reference, st.quality_ok, st.failed);
  return st;
}

Transport read_transport(const io::H5Reader& r, const std::string& file) {
  Transport t;
  t.file = file;
  t.size_ratio = scene_size_ratio(r.attribute_string("/", "scene"));
  const auto P = [&](const char* name) { return r.doubles(std::string("/points/") + name); };
  t.c_l = P("c_l");
  t.alpha = P("alpha");
  t.shear_rate = P("shear_rate");
  t.beds = P("beds");
  t.inertial_number = P("inertial_number");
  t.pressure = P("pressure");
  t.K = P("K");
  t.K_se = P("K_se");
  t.K_bed = P("K_bed");
  t.K_bed_se = P("K_bed_se");
  t.c_d = P("c_d");
  t.c_d_se = P("c_d_se");
  t.D = P("D_all");
  t.D_se = P("D_all_se");
  t.D_scaled = P("D_scaled");
  t.D_scaled_se = P("D_scaled_se");
  require_same_length(file, "/points", t.c_l.size(), t.alpha, t.shear_rate, t.beds, t.inertial_number, t.pressure, t.K,
                      t.K_se, t.K_bed, t.K_bed_se, t.c_d, t.c_d_se, t.D, t.D_se, t.D_scaled, t.D_scaled_se);
  for (std::size_t k = 0; k < t.c_l.size(); ++k) {
    const std::string g = "/points/profile_" + std::to_string(k);
    t.z.push_back(r.doubles(g + "/z"));
    t.D_z.push_back(r.doubles(g + "/D"));
    t.D_z_se.push_back(r.doubles(g + "/D_se"));
    require_same_length(file, g, t.z.back().size(), t.D_z.back(), t.D_z_se.back());
  }
  return t;
}

// Reads one file into `in`, or records why it was skipped.
void read_one(const fs::path& path, const std::string& shown, Inputs& in) {
  try {
    const io::H5Reader r(path);
    if (r.exists("/points/c_d")) {
      in.transport.push_back(read_transport(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "transport: drag and diffusivity"));
    } else if (r.exists("/points/F_hat_l")) {
      in.calibrations.push_back(read_calibration(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "calibration"));
    } else if (r.exists("/fields/c")) {
      in.fields.push_back(read_fields(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "continuum fields"));
    } else if (r.exists("/table/integrator")) {
      in.benches.push_back(read_bench(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "continuum benchmark"));
    } else if (r.exists("/results") && r.exists("/series/F_hat_l")) {
      in.dem_runs.push_back(read_dem_run(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "DEM run"));
    } else if (r.exists("/study/F_hat_l")) {
      in.studies.push_back(read_study(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "DEM " + in.studies.back().kind + " study"));
    } else if (r.exists("/dem/steady_c_l") && r.exists("/predictions")) {
      in.free_segregation.push_back(read_free_segregation(r, shown));
      in.provenance.push_back(provenance_of(r, shown, "free segregation: DEM vs continuum"));
    } else if (r.exists("/free_segregation/z")) {
      in.provenance.push_back(provenance_of(r, shown, "free segregation: DEM profiles"));
    } else if (r.exists("/closures/c_l")) {
      const Provenance p = provenance_of(r, shown, "closure table");
      const double R = scene_size_ratio(p.scene);
      if (R >= 1.0) in.closure_table_ratios.push_back(R);
      in.provenance.push_back(p);
    } else {
      in.notices.push_back(shown + ": not a result segflow writes (no /points, /fields, /table, /results, /study or /closures); skipped");
    }
  } catch (const std::exception& e) {
    std::string why = e.what();
    if (why.rfind(shown, 0) != 0 && why.rfind(path.string(), 0) != 0) why = shown + ": " + why;
    in.notices.push_back(why + "; skipped");
  }
}

// Reads the file once in a child process first. The HDF5 library itself can crash or loop on a
// corrupt file (a damaged object header); the child takes that fall, and the report skips the
// file with a notice instead of dying. Returns false (and records why) when the child did not
// finish cleanly; a file the child read (or refused with an error) is then read here for real.
bool survives_reading(const fs::path& path, const std::string& shown, Inputs& in) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return true;  // no child to be had: read directly
  if (pid == 0) {
    // the child's messages (HDF5's error stack, a sanitizer's report of the library's fall) are
    // not the report's: its exit status says all the parent needs
    const int null_fd = open("/dev/null", O_WRONLY);
    if (null_fd >= 0) {
      dup2(null_fd, 1);
      dup2(null_fd, 2);
    }
    try {
      Inputs scratch;
      read_one(path, shown, scratch);
    } catch (...) {
    }
    _exit(0);
  }
  constexpr int kLimitMs = 20000;
  int status = 0;
  for (int waited = 0;; waited += 10) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return true;
    if (waited >= kLimitMs) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      in.notices.push_back(shown + ": reading it did not finish in " + std::to_string(kLimitMs / 1000) +
                           " s (a corrupt file?); skipped");
      return false;
    }
    usleep(10000);
  }
  if (WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0)) {
    in.notices.push_back(shown + ": the HDF5 library failed reading it (" +
                         (WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) : std::string("abort")) +
                         ": a corrupt file); skipped");
    return false;
  }
  return true;
}

bool skipped_name(const fs::path& p) {
  const std::string n = p.filename().string();
  return n == "report_data.h5" || n.find("checkpoint") != std::string::npos || n.rfind('.', 0) == 0;
}

// A calibration's (or a study's) per-point dem_run.h5 files are represented by its summary file.
bool inside_calibration(const fs::path& file, const fs::path& root) {
  if (file.filename() != "dem_run.h5") return false;
  for (fs::path q = file.parent_path().parent_path(); !q.empty(); q = q.parent_path()) {
    std::error_code ec;
    if (fs::exists(q / "calibration.h5", ec)) return true;
    for (const fs::directory_entry& e : fs::directory_iterator(q, ec)) {  // study_<kind>.h5, any kind
      const std::string n = e.path().filename().string();
      if (n.rfind("study_", 0) == 0 && e.path().extension() == ".h5") return true;
    }
    if (fs::equivalent(q, root, ec) || q == q.parent_path()) break;
  }
  return false;
}

}  // namespace

Inputs read_inputs(const std::vector<fs::path>& paths) {
  Inputs in;
  std::vector<std::pair<fs::path, std::string>> files;
  for (const fs::path& p : paths) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      files.emplace_back(p, p.string());
    } else if (fs::is_directory(p, ec)) {
      std::vector<fs::path> found;
      for (auto it = fs::recursive_directory_iterator(p, fs::directory_options::skip_permission_denied, ec);
           it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        if (it->is_regular_file(ec) && it->path().extension() == ".h5" && !skipped_name(it->path()) &&
            !inside_calibration(it->path(), p))
          found.push_back(it->path());
      }
      std::sort(found.begin(), found.end());
      found.erase(std::unique(found.begin(), found.end()), found.end());
      for (const fs::path& f : found) files.emplace_back(f, f.string());
    } else {
      throw std::invalid_argument(p.string() + ": no such file or folder");
    }
  }
  if (files.empty()) in.notices.push_back("no HDF5 files found in the inputs given");
  for (const auto& [path, shown] : files)
    if (survives_reading(path, shown, in)) read_one(path, shown, in);
  return in;
}

}  // namespace segflow::report
