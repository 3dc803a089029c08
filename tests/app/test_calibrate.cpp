// Calibration sweeps: the fit stage end to end on synthetic point files (no DEM), resume that
// skips finished points and reruns exactly the changed ones (tiny real DEM runs), and bad sweep
// specifications refused before anything is written.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <iostream>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <algorithm>

#include "calibrate/calibration.hpp"
#include "calibrate/sweep.hpp"
#include "calibrate/replicas.hpp"
#include "closures/closure.hpp"
#include "closures/fit.hpp"
#include "io/closure_io.hpp"
#include "io/h5.hpp"
#include "tests/support.hpp"

namespace fs = std::filesystem;
using namespace segflow;
using segflow::testing::fresh_dir;

namespace {

int run(const std::string& args) {
  const int st = std::system((std::string(SEGFLOW_BIN) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

const std::string kTiny = std::string(SEGFLOW_SOURCE_DIR) + "/tests/data/calibrate_tiny.toml";

fs::file_time_type mtime(const fs::path& p) { return fs::last_write_time(p); }

// A finished run's dem_run.h5 as a sweep reads it: the forces, one error for every error
// attribute, and the quality flag.
void write_synthetic_run(const calibrate::SweepPoint& p, double F_l, double F_s, double error, bool quality_ok) {
  fs::create_directories(p.dir);
  io::H5Writer w(calibrate::point_result_file(p));
  w.group("/results");
  w.attribute("/results", "c_l", p.c_l);
  w.attribute("/results", "F_hat_l", F_l);
  w.attribute("/results", "F_hat_s", F_s);
  for (const char* k : {"F_hat_l_se", "F_hat_s_se", "F_hat_l_block_std", "F_hat_s_block_std"}) w.attribute("/results", k, error);
  for (const char* k : {"sum_rule_residual", "inertial_number", "solid_fraction", "wall_seconds"}) w.attribute("/results", k, 0.0);
  w.group("/quality");
  w.attribute("/quality", "all_ok", std::int64_t{quality_ok ? 1 : 0});
  // a failing run fails the core-slope check (a run without a force series keeps its own
  // stationarity verdict)
  w.attribute("/quality", "slope_ok", std::int64_t{quality_ok ? 1 : 0});
  for (const char* k : {"delta_ok", "lid_ok", "stationary_ok"}) w.attribute("/quality", k, std::int64_t{1});
  w.commit();
}

}  // namespace

TEST_CASE("calibrate --fit-only on synthetic point files recovers the closure", "[calibrate]") {
  const fs::path d = fresh_dir("cal_fit");
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  opt.overrides = {"calibrate.concentrations=[0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9]"};
  const auto pts = calibrate::sweep_points(opt, d);
  REQUIRE(pts.size() == 7);
  const closures::Closure truth = closures::Closure::tanh(1.3, 0.4);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (const auto& p : pts) {
    write_synthetic_run(p, truth.F_l(p.c_l) + noise(rng), truth.F_s(p.c_l) + noise(rng), 0.01, true);
  }
  REQUIRE(run("calibrate " + kTiny + " --fit-only -o " + d.string() + " --set 'calibrate.concentrations=[0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9]'") == 0);
  const io::ClosureFile cf = io::read_closure_file((d / "closure.toml").string());
  REQUIRE(cf.closures.count(closures::Model::tanh));
  const auto lim = cf.closures.at(closures::Model::tanh).limits();
  io::H5Reader r(d / "calibration.h5");
  const double el = r.attribute_double("/fits/R2/tanh_large", "F_l0_error"), es = r.attribute_double("/fits/R2/tanh_large", "F_s0_error");
  CHECK(std::fabs(lim.F_l0 - 1.3) < 3.0 * el);
  CHECK(std::fabs(lim.F_s0 - 0.4) < 3.0 * es);
  // ... and the errors are the right size, not merely large enough to pass the two checks above:
  // the scatter of the limits over refits of 300 independent noisy data sets of the same design
  // (Monte Carlo) is what a stated error must match (within a factor of two: the stated one comes
  // from one data set's residuals and the pooled error scale)
  {
    std::vector<double> fl, fs;
    std::normal_distribution<double> n01(0.0, 0.01);
    for (int k = 0; k < 300; ++k) {
      std::vector<closures::ForcePoint> q;
      for (const auto& p : pts) q.push_back({closures::Species::large, p.c_l, truth.F_l(p.c_l) + n01(rng), 0.01});
      const closures::FitResult f = closures::fit_closure(closures::Model::tanh, q, closures::FitSpecies::large);
      fl.push_back(f.values[0]);
      fs.push_back(f.values[1]);
    }
    auto sd = [](const std::vector<double>& v) {
      double m = 0.0, s2 = 0.0;
      for (double x : v) m += x / static_cast<double>(v.size());
      for (double x : v) s2 += (x - m) * (x - m);
      return std::sqrt(s2 / static_cast<double>(v.size() - 1));
    };
    INFO("stated " << el << ", " << es << "; Monte Carlo " << sd(fl) << ", " << sd(fs));
    CHECK(el < 2.0 * sd(fl));
    CHECK(el > 0.5 * sd(fl));
    CHECK(es < 2.0 * sd(fs));
    CHECK(es > 0.5 * sd(fs));
  }
  // the covariance the report's c_crit errors need: its diagonal is the errors squared, and the
  // tanh limits are correlated (both set the transition), so the off-diagonal is not zero
  std::vector<std::size_t> dims;
  const auto cov = r.doubles("/fits/R2/tanh_large/covariance", &dims);
  REQUIRE(dims == std::vector<std::size_t>{2, 2});
  CHECK(cov[0] == Approx(el * el).epsilon(1e-12));
  CHECK(cov[3] == Approx(es * es).epsilon(1e-12));
  CHECK(cov[1] == Approx(cov[2]).epsilon(1e-12));
  CHECK(std::fabs(cov[1]) > 1e-3 * el * es);
  CHECK(r.doubles("/points/c_l").size() == 7);
  // calibration.h5 is itself a force-point file for `segflow closure fit`.
  CHECK(io::read_force_points((d / "calibration.h5").string()).size() == 14);
  fs::remove_all(d);
}

TEST_CASE("a sweep whose box depends on concentration resolves and records each point's box", "[calibrate]") {
  const fs::path d = fresh_dir("cal_dilute_box");
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  const auto plain = calibrate::sweep_points(opt, d);
  opt.overrides = {"calibrate.dilute_below=0.5", "calibrate.dilute_box=[5.0, 3.5, 4.0]"};
  const auto pts = calibrate::sweep_points(opt, d);
  REQUIRE(pts.size() == 2);
  // c_l = 0.3 in the dilute box, c_l = 0.7 in the scene's own
  CHECK(pts[0].c_l == Approx(0.3));
  CHECK(pts[0].box_length == 5.0);
  CHECK(pts[0].box_width == 3.5);
  CHECK(pts[0].box_depth == 4.0);
  CHECK(pts[1].box_length == 4.0);
  CHECK(pts[1].box_width == 3.0);
  CHECK(pts[1].box_depth == 3.0);
  // the point's own scene says so (its DEM run reads it), and only the dilute point is a new point
  CHECK_THAT(pts[0].scene_text, Catch::Contains("length = 5"));
  CHECK(pts[0].hash != plain[0].hash);
  CHECK(pts[1].hash == plain[1].hash);
  // the runs record the box they ran in
  REQUIRE(run("calibrate " + kTiny + " -o " + d.string() +
              " --set calibrate.dilute_below=0.5 --set 'calibrate.dilute_box=[5.0, 3.5, 4.0]'") == 0);
  const io::H5Reader r(d / "calibration.h5");
  const auto length = r.doubles("/runs/box_length"), depth = r.doubles("/runs/box_depth");
  REQUIRE(length.size() == 2);
  CHECK(length[0] == 5.0);
  CHECK(length[1] == 4.0);
  CHECK(depth[0] == 4.0);
  CHECK(depth[1] == 3.0);
  // one key without the other, or a box that is not three numbers: refused, naming the key
  opt.overrides = {"calibrate.dilute_below=0.5"};
  CHECK_THROWS_WITH(calibrate::sweep_points(opt, d), Catch::Contains("calibrate.dilute_below"));
  opt.overrides = {"calibrate.dilute_box=[5.0, 3.5, 4.0]"};
  CHECK_THROWS_WITH(calibrate::sweep_points(opt, d), Catch::Contains("calibrate.dilute_box"));
  opt.overrides = {"calibrate.dilute_below=0.5", "calibrate.dilute_box=[5.0, 3.5]"};
  CHECK_THROWS_WITH(calibrate::sweep_points(opt, d), Catch::Contains("three numbers"));
  fs::remove_all(d);
}

TEST_CASE("calibrate resumes: finished points are skipped, a changed parameter reruns exactly its points", "[calibrate]") {
  const fs::path d = fresh_dir("cal_resume");
  REQUIRE(run("calibrate " + kTiny + " -o " + d.string()) == 0);
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  const auto pts = calibrate::sweep_points(opt, d);
  REQUIRE(pts.size() == 2);
  for (const auto& p : pts) REQUIRE(fs::exists(calibrate::point_result_file(p)));
  const auto t0 = mtime(calibrate::point_result_file(pts[0])), t1 = mtime(calibrate::point_result_file(pts[1]));
  // A rerun of the same scene does no DEM work.
  REQUIRE(run("calibrate " + kTiny + " -o " + d.string()) == 0);
  CHECK(mtime(calibrate::point_result_file(pts[0])) == t0);
  CHECK(mtime(calibrate::point_result_file(pts[1])) == t1);
  // Replacing one concentration runs one new point and keeps the other.
  REQUIRE(run("calibrate " + kTiny + " -o " + d.string() + " --set 'calibrate.concentrations=[0.3, 0.5]'") == 0);
  CHECK(mtime(calibrate::point_result_file(pts[0])) == t0);
  opt.overrides = {"calibrate.concentrations=[0.3, 0.5]"};
  const auto changed = calibrate::sweep_points(opt, d);
  CHECK(changed[0].dir == pts[0].dir);
  CHECK(changed[1].dir != pts[1].dir);
  CHECK(fs::exists(calibrate::point_result_file(changed[1])));
  // A DEM parameter changes every point's identity; settings the DEM does not read change none.
  opt.overrides = {"dem.run.shear_time=0.12"};
  for (std::size_t k = 0; k < 2; ++k) CHECK(calibrate::sweep_points(opt, d)[k].hash != pts[k].hash);
  opt.overrides = {"calibrate.jobs=1", "output.dir=elsewhere", "continuum.depth=0.1", "closure.points=11"};
  for (std::size_t k = 0; k < 2; ++k) CHECK(calibrate::sweep_points(opt, d)[k].hash == pts[k].hash);
  // Reworded help comments keep the identity; a changed [dem] value does not.
  const std::string text = pts[0].scene_text;
  const std::string reworded = std::regex_replace(text, std::regex("  # [^\n]*"), "  # reworded help");
  REQUIRE(reworded != text);
  CHECK(calibrate::point_hash(reworded) == pts[0].hash);
  const std::string other = std::regex_replace(text, std::regex("\nseed = 1  #"), "\nseed = 7  #");
  REQUIRE(other != text);
  CHECK(calibrate::point_hash(other) != pts[0].hash);
  fs::remove_all(d);
}

TEST_CASE("bad sweep specifications exit 2 and write nothing", "[calibrate]") {
  const fs::path d = fresh_dir("cal_bad");
  for (const char* bad : {"calibrate.concentrations=[]", "calibrate.concentrations=[0.3, 1.2]",
                          "calibrate.concentrations=[0.0, 0.5]", "calibrate.concentrations=[0.3, 0.3]",
                          "calibrate.size_ratios=[0.5]", "calibrate.jobs=0"}) {
    INFO(bad);
    CHECK(run("calibrate " + kTiny + " -o " + (d / "out").string() + " --set '" + bad + "'") == 2);
    CHECK_FALSE(fs::exists(d / "out"));
  }
  fs::remove_all(d);
}

TEST_CASE("SLURM emission writes a job array of every point and their scenes", "[calibrate]") {
  const fs::path d = fresh_dir("cal_slurm");
  REQUIRE(run("calibrate " + kTiny + " -o " + d.string() + " --emit-slurm " + (d / "job.sh").string()) == 0);
  const std::string script = [&] {
    std::ifstream in(d / "job.sh");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  CHECK_THAT(script, Catch::Contains("#SBATCH --array=0-1"));
  CHECK_THAT(script, Catch::Contains("--fit-only"));
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  for (const auto& p : calibrate::sweep_points(opt, d)) {
    CHECK(fs::exists(p.dir / "scene.toml"));
    CHECK_THAT(script, Catch::Contains(fs::absolute(p.dir).string()));
    CHECK_FALSE(fs::exists(calibrate::point_result_file(p)));  // nothing was run
  }
  // The fit job sees the sweep's overrides: without them it would look for another scene's points.
  const fs::path e = fresh_dir("cal_slurm_set");
  REQUIRE(run("calibrate " + kTiny + " -o " + e.string() + " --set dem.box.width=4.5 --emit-slurm " +
              (e / "job.sh").string()) == 0);
  std::ifstream in(e / "job.sh");
  const std::string with_set((std::istreambuf_iterator<char>(in)), {});
  const std::size_t fit = with_set.find("--fit-only");
  REQUIRE(fit != std::string::npos);
  const std::size_t line = with_set.rfind("--wrap=", fit);
  CHECK(with_set.substr(line, fit - line).find("--set 'dem.box.width=4.5'") != std::string::npos);
  fs::remove_all(e);
  // Paths a shell would split or expand (a space, quotes, $) come back whole: bash reads the
  // script's point list and the fit job's wrapped command (sbatch stubbed) into the same words.
  const fs::path odd = fresh_dir("cal_slurm_odd") / "out dir 'q' $HOME \"x\"";
  auto sq = [](const std::string& v) {  // this test's own shell quoting of the odd path
    std::string q = "'";
    for (char c : v) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  REQUIRE(run("calibrate " + kTiny + " -o " + sq(odd.string()) + " --set dem.box.width=4.5 --emit-slurm " +
              (odd.parent_path() / "job.sh").string()) == 0);
  const fs::path words = odd.parent_path() / "words.txt";
  const std::string probe =
      "cd '" + odd.parent_path().string() + "' && bash -c '"
      "sbatch() { for a; do case $a in --wrap=*) eval \"set -- ${a#--wrap=}\"; printf \"%s\\n\" \"$@\";; esac; done; }; "
      "SLURM_ARRAY_TASK_ID=0; SLURM_ARRAY_JOB_ID=1; eval \"$(sed -n \"/^points=(/,/^fi$/p\" job.sh)\"; "
      "printf \"%s\\n\" \"${points[@]}\"' > words.txt";
  REQUIRE(std::system(probe.c_str()) == 0);
  std::ifstream w(words);
  std::vector<std::string> got;
  for (std::string l; std::getline(w, l);) got.push_back(l);
  CHECK(std::find(got.begin(), got.end(), fs::absolute(odd).string()) != got.end());   // the fit's -o
  CHECK(std::find(got.begin(), got.end(), "dem.box.width=4.5") != got.end());          // its --set
  io::SceneOptions oo;
  oo.scene_path = kTiny;
  oo.overrides = {"dem.box.width=4.5"};
  for (const auto& p : calibrate::sweep_points(oo, odd))
    CHECK(std::find(got.begin(), got.end(), fs::absolute(p.dir).string()) != got.end());  // the point list
  fs::remove_all(odd.parent_path());
  fs::remove_all(d);
}

TEST_CASE("the cost study: one run per distinct setting, biases against each dimension's reference", "[calibrate][study]") {
  const fs::path d = fresh_dir("study_cost");
  REQUIRE(run("calibrate " + kTiny + " --study cost --jobs 2 -o " + d.string() +
              " --set dem.box.width=4 --set dem.run.sample_interval=0.0025") == 0);
  io::H5Reader r(d / "study_cost" / "study_cost.h5");
  const auto dim = r.strings("/study/dimension"), point = r.strings("/study/point");
  const auto F = r.doubles("/study/F_hat_l"), bias = r.doubles("/study/bias"), se = r.doubles("/study/sigma_l");
  const auto ref = r.integers("/study/reference"), failed = r.integers("/study/failed");
  REQUIRE(dim.size() == 13);  // box x3, window x4, dt x3, t_c x3
  // rows that are the scene itself (box x1, dt = t_c/20, t_c as given) are one run, read once
  std::set<std::string> runs(point.begin(), point.end());
  CHECK(runs.size() == 8);
  for (std::size_t k = 0; k < dim.size(); ++k) {
    INFO(dim[k] << " row " << k);
    REQUIRE(failed[k] == 0);
    REQUIRE(std::isfinite(F[k]));
    CHECK(se[k] > 0.0);
    std::size_t rk = dim.size();
    for (std::size_t j = 0; j < dim.size(); ++j)
      if (ref[j] && dim[j] == dim[k]) rk = j;
    REQUIRE(rk < dim.size());
    CHECK(bias[k] == Approx(F[k] - F[rk]).margin(1e-12));
  }
  // the longest window is the long run's own window: cutting its series reproduces its F_hat_l
  for (std::size_t k = 0; k < dim.size(); ++k)
    if (dim[k] == "duration" && ref[k]) {
      io::H5Reader run_file(d / "study_cost" / "points" / point[k] / "dem_run.h5");
      CHECK(F[k] == Approx(run_file.attribute_double("/results", "F_hat_l")).epsilon(1e-12));
    }
  CHECK(fs::exists(d / "study_cost" / "study_cost.csv"));
  fs::remove_all(d);
}

TEST_CASE("mpirun -np 2 over a tiny sweep gives the serial run's result set", "[calibrate][mpi]") {
#ifndef SEGFLOW_MPIEXEC
  // CTest reports this test as skipped (SKIP_REGULAR_EXPRESSION in tests/CMakeLists.txt), not passed.
  std::cout << "SKIPPED: segflow was built without MPI" << std::endl;
  WARN("SKIPPED: segflow was built without MPI");
#else
  const fs::path d = fresh_dir("calibrate_mpi");
  REQUIRE(run("calibrate " + kTiny + " -o " + (d / "serial").string()) == 0);
  // root in CI: Open MPI refuses root unless told; the sanitizers would report MPI's own
  // allocations at exit as leaks
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 " +
                          std::string(SEGFLOW_MPIEXEC) + " --oversubscribe -np 2 " + SEGFLOW_BIN + " calibrate " + kTiny +
                          " -o " + (d / "mpi").string() + " > " + (d / "mpi.log").string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(d / "mpi.log");
  const std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  INFO(log);
  REQUIRE(WIFEXITED(st));
  REQUIRE(WEXITSTATUS(st) == 0);
  CHECK(log.find("MPI rank 0 of 2: 1 of the 2 points") != std::string::npos);
  CHECK(log.find("MPI rank 1 of 2: 1 of the 2 points") != std::string::npos);
  io::H5Reader a(d / "serial" / "calibration.h5"), b(d / "mpi" / "calibration.h5");
  // every run is a one-thread DEM run, bit-for-bit reproducible wherever it ran (the tiny runs fail
  // their quality checks, so the runs, not the points, carry the numbers)
  for (const char* ds : {"/runs/c_l", "/runs/F_hat_l", "/runs/sigma_autocorr_l", "/runs/F_hat_s", "/runs/sigma_autocorr_s"}) {
    INFO(ds);
    const auto x = a.doubles(ds);
    REQUIRE(x.size() == 2);
    for (double v : x) CHECK(std::isfinite(v));
    CHECK(x == b.doubles(ds));
  }
  fs::remove_all(d);
#endif
}

TEST_CASE("replicas: a point's sigma carries its runs' scatter, pooled over the mixtures, and the fit uses it",
          "[calibrate][replicas]") {
  // synthetic runs: two beds per point whose means differ by far more than each run's own error
  const fs::path d = fresh_dir("cal_replicas");
  const std::string conc = "calibrate.concentrations=[0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9]";
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  opt.overrides = {conc, "calibrate.replicas=2"};
  const auto pts = calibrate::sweep_points(opt, d);
  REQUIRE(pts.size() == 14);
  CHECK(pts[0].seed != pts[1].seed);
  CHECK(pts[0].hash != pts[1].hash);
  const closures::Closure truth = closures::Closure::tanh(1.3, 0.4);
  for (const auto& p : pts) {
    const double offset = p.replica == 0 ? 0.02 : -0.02;  // a bed offset; each run claims 0.001
    write_synthetic_run(p, truth.F_l(p.c_l) + offset, truth.F_s(p.c_l) - offset * p.c_l / (1.0 - p.c_l), 0.001, true);
  }
  REQUIRE(run("calibrate " + kTiny + " --fit-only -o " + d.string() + " --set '" + conc + "' --set calibrate.replicas=2") == 0);
  io::H5Reader r(d / "calibration.h5");
  const auto sigma = r.doubles("/points/sigma_l"), sa = r.doubles("/points/sigma_autocorr_l");
  const auto sr = r.doubles("/points/sigma_replica_l"), F = r.doubles("/points/F_hat_l");
  REQUIRE(sigma.size() == 7);
  CHECK(r.integers("/runs/seed").size() == 14);
  // every mixture's beds differ by 0.04: s / sqrt(2) = 0.02. Its own replica error has one degree
  // of freedom (t_1); pooled over the seven mixtures, seven (t_7), and k = 0.02 / sigma_autocorr.
  const double own = calibrate::replica_t_factor(2) * 0.02, pooled = calibrate::replica_t_factor(8) * 0.02;
  const auto sp = r.doubles("/points/sigma_pooled_l"), kk = r.doubles("/points/error_scale_l");
  for (std::size_t k = 0; k < 7; ++k) {
    CHECK(sa[k] == Approx(std::sqrt(2.0) * 0.001 / 2.0));
    CHECK(sr[k] == Approx(own));
    CHECK(sp[k] == Approx(pooled));
    CHECK(sigma[k] == Approx(std::max(pooled, own)));  // the mixture's own replicas are a floor (calibrate.point_errors)
    CHECK(kk[k] == Approx(0.02 / sa[k]));
    CHECK(F[k] == Approx(truth.F_l(r.doubles("/points/c_l")[k])).margin(1e-12));  // the offsets cancel
  }
  // the fit weighs the points by the replica error: its F_l0 error is of that order, not the 0.001
  // the runs claimed
  const double el = r.attribute_double("/fits/R2/tanh_large", "F_l0_error");
  CHECK(el > 0.005);
  // the same points as CSV, with the scene that made them
  std::ifstream csv(d / "calibration_points.csv");
  int rows = 0, scene_lines = 0;
  for (std::string line; std::getline(csv, line);) {
    if (line.rfind("# scene: ", 0) == 0) ++scene_lines;
    else if (!line.empty() && line[0] != '#' && line.rfind("size_ratio,", 0) != 0) ++rows;
  }
  CHECK(rows == 7);
  CHECK(scene_lines > 50);
  fs::remove_all(d);
}

TEST_CASE("an intruder point: one large sphere in a tiny bed runs end to end", "[calibrate][intruder]") {
  const fs::path d = fresh_dir("cal_intruder");
  REQUIRE(run("dem " + kTiny + " -o " + d.string() + " --set dem.c_l=0.03") == 0);
  io::H5Reader r(d / "dem_run.h5");
  CHECK(r.attribute_int("/results", "n_large") >= 1);
  CHECK(r.attribute_int("/results", "n_large") <= 2);
  const double Fl = r.attribute_double("/results", "F_hat_l"), Fs = r.attribute_double("/results", "F_hat_s");
  const double c = r.attribute_double("/results", "c_l");
  CHECK(std::isfinite(Fl));
  CHECK(std::fabs(c * Fl + (1.0 - c) * Fs - 1.0) < 1e-9);
  // the spring of that one sphere is the whole species' spring: K_r Delta / N_l with N_l = 1 or 2
  CHECK(r.attribute_double("/results", "restoring_kappa") == Approx(10.0).epsilon(1e-9));  // the default, resolved
  CHECK(r.attribute_double("/results", "restoring_stiffness") > 0.0);
  fs::remove_all(d);
}

TEST_CASE("kappa and stiffness at once: exit 2, nothing written", "[calibrate][scene]") {
  const fs::path d = fresh_dir("cal_both_springs");
  // one file that gives both
  const std::string both = (d / "both.toml").string();
  std::ofstream(both) << "base = \"" << SEGFLOW_SOURCE_DIR << "/cases/shear_cell_quick.toml\"\n"
                      << "[dem.restoring_spring]\nkappa = 5.0\nstiffness = 100.0\n";
  const std::string log = (d / "log.txt").string();
  const int st = std::system((std::string(SEGFLOW_BIN) + " dem " + both + " -o " + (d / "out").string() + " > " + log +
                              " 2>&1").c_str());
  CHECK(WEXITSTATUS(st) == 2);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("both.toml") && Catch::Contains("dem.restoring_spring.kappa") &&
                       Catch::Contains("dem.restoring_spring.stiffness"));
  CHECK(run("calibrate " + kTiny + " -o " + (d / "out").string() +
            " --set dem.restoring_spring.stiffness=100 --set dem.restoring_spring.kappa=5") == 2);
  // a stabilizer relaxation time the explicit step cannot resolve (dt = 7.5e-6 s) is bad input too
  CHECK(run("dem " + kTiny + " -o " + (d / "out").string() + " --set dem.shear_stabilizer.relaxation_time=1e-7") == 2);
  CHECK_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST_CASE("a point asked for two replicas with only one passing its checks is left out of the fit", "[calibrate][replicas]") {
  const fs::path d = fresh_dir("cal_one_replica");
  const std::string conc = "calibrate.concentrations=[0.2, 0.35, 0.5, 0.65, 0.8]";
  io::SceneOptions opt;
  opt.scene_path = kTiny;
  opt.overrides = {conc, "calibrate.replicas=2"};
  const auto pts = calibrate::sweep_points(opt, d);
  REQUIRE(pts.size() == 10);
  const closures::Closure truth = closures::Closure::tanh(1.3, 0.4);
  for (const auto& p : pts) {
    // the second bed at c_l = 0.5 fails its checks
    write_synthetic_run(p, truth.F_l(p.c_l) + (p.replica == 0 ? 0.01 : -0.01), truth.F_s(p.c_l), 0.01, !(p.c_l == 0.5 && p.replica == 1));
  }
  REQUIRE(run("calibrate " + kTiny + " --fit-only -o " + d.string() + " --set '" + conc + "' --set calibrate.replicas=2") == 0);
  io::H5Reader r(d / "calibration.h5");
  const auto ok = r.integers("/points/quality_ok"), used = r.integers("/points/replicas_used");
  const auto c = r.doubles("/points/c_l");
  REQUIRE(ok.size() == 5);
  for (std::size_t k = 0; k < 5; ++k) {
    INFO("c_l = " << c[k]);
    CHECK(ok[k] == (c[k] == 0.5 ? 0 : 1));
    CHECK(used[k] == (c[k] == 0.5 ? 0 : 2));
  }
  CHECK(r.attribute_int("/fits/R2/tanh_large", "points") == 4);
  fs::remove_all(d);
}

TEST_CASE("the stabilizer study: every row's bias is against the scene's own gain", "[calibrate][study]") {
  const fs::path d = fresh_dir("study_stab");
  REQUIRE(run("calibrate " + kTiny + " --study stabilizer --jobs 2 -o " + d.string() +
              " --set calibrate.replicas=1 --set dem.box.width=4 --set dem.shear_stabilizer.gain=0.02") == 0);
  io::H5Reader r(d / "study_stabilizer" / "study_stabilizer.h5");
  const auto dim = r.strings("/study/dimension");
  const auto F = r.doubles("/study/F_hat_l"), bias = r.doubles("/study/bias");
  const auto ref = r.integers("/study/reference");
  const auto value = r.doubles("/study/value");
  REQUIRE(dim.size() == 9);  // six gains, three relaxation times
  std::size_t rk = dim.size();
  for (std::size_t k = 0; k < dim.size(); ++k)
    if (ref[k]) rk = k;
  REQUIRE(rk < dim.size());
  CHECK(value[rk] == Approx(0.02));  // the command line's gain is the scene's, and the reference
  for (std::size_t k = 0; k < dim.size(); ++k) {
    INFO(dim[k] << " row " << k);
    REQUIRE(std::isfinite(F[k]));
    CHECK(bias[k] == Approx(F[k] - F[rk]).margin(1e-12));
  }
  // one form only (calibrate.study_stabilizer_forms): the mass-scaled rows, the first of them (the
  // scene's pull on a large sphere) the reference
  const fs::path m = fresh_dir("study_stab_mass");
  REQUIRE(run("calibrate " + kTiny + " --study stabilizer --jobs 2 -o " + m.string() +
              " --set calibrate.replicas=1 --set dem.box.width=4 --set dem.shear_stabilizer.gain=0.02"
              " --set calibrate.study_stabilizer_forms=mass-scaled") == 0);
  io::H5Reader rm(m / "study_stabilizer" / "study_stabilizer.h5");
  const auto mdim = rm.strings("/study/dimension");
  const auto mref = rm.integers("/study/reference");
  const auto mbias = rm.doubles("/study/bias");
  REQUIRE(mdim.size() == 3);
  CHECK(mref[0] == 1);
  for (std::size_t k = 0; k < mdim.size(); ++k) {
    CHECK(mdim[k] == "mass-scaled");
    CHECK(std::isfinite(mbias[k]));
  }
  fs::remove_all(d);
  fs::remove_all(m);
}

TEST_CASE("the sweep's time-remaining estimate follows simulated two-job schedules", "[calibrate]") {
  // Greedy two-slot schedules of 24 runs whose durations follow their work (a sweep over c_l: the
  // first runs six times the last) with +-20 % noise, 20 noise draws. At every finish the estimate
  // sees what the sweep sees (the finished runs' work and durations, the running runs' work and
  // elapsed time, the queue) and is held against the schedule's true remaining time. It fails if
  // the job count divides twice (the rate already has the parallelism in it), if runs are counted
  // instead of weighed, or if the runs in progress are taken as not started.
  const std::size_t runs = 24, jobs = 2;
  std::vector<double> work;
  for (std::size_t k = 0; k < runs; ++k) work.push_back(6.0 - 5.0 * static_cast<double>(k / 3) / 7.0);  // 8 mixtures x 3
  std::vector<double> worst_per_draw;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> noise(0.8, 1.2);
    std::vector<double> start(runs), end(runs), free_at(jobs, 0.0);
    for (std::size_t k = 0; k < runs; ++k) {
      auto w = std::min_element(free_at.begin(), free_at.end());
      start[k] = *w;
      *w += 60.0 * work[k] * noise(rng);
      end[k] = *w;
    }
    const double last = *std::max_element(end.begin(), end.end());
    double worst = 0.0;
    for (std::size_t f = 0; f < runs; ++f) {
      const double now = end[f];
      if (now >= last) continue;
      segflow::calibrate::SweepClock c;
      for (std::size_t k = 0; k < runs; ++k) {
        if (end[k] <= now) {
          c.finished_work += work[k];
          c.finished_seconds += end[k] - start[k];
        } else if (start[k] <= now) {
          c.running_work.push_back(work[k]);
          c.running_elapsed.push_back(now - start[k]);
        } else {
          c.queued_work.push_back(work[k]);
        }
      }
      const double truth = last - now;
      if (truth < 30.0) continue;  // the last half-minute: any estimate is a guess at the noise
      worst = std::max(worst, std::fabs(segflow::calibrate::sweep_time_remaining(c, jobs) / truth - 1.0));
    }
    worst_per_draw.push_back(worst);
  }
  std::sort(worst_per_draw.begin(), worst_per_draw.end());
  INFO("largest relative error over a sweep, median and worst over 20 draws: " << worst_per_draw[10] << ", "
                                                                             << worst_per_draw.back());
  CHECK(worst_per_draw[10] < 0.25);
  CHECK(worst_per_draw.back() < 0.5);
  // more slots than runs left: the queued run takes a free slot at once
  segflow::calibrate::SweepClock c;
  c.finished_work = 10.0;
  c.finished_seconds = 100.0;  // 0.1 work per second and slot
  c.running_work = {2.0};
  c.running_elapsed = {5.0};
  c.queued_work = {1.0};
  CHECK(segflow::calibrate::sweep_time_remaining(c, 8) == Approx(15.0).epsilon(1e-12));
  CHECK(segflow::calibrate::sweep_time_remaining(segflow::calibrate::SweepClock{}, 2) == 0.0);  // no rate yet
}
