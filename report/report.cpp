#include "report/report.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "io/atomic_file.hpp"
#include "report/html.hpp"
#include "report/inputs.hpp"
#include "report/sections.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace segflow::report {

namespace {

constexpr double kPlotTimeout = 300.0;  // [s] a plotter that hangs must not hang the report

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
  return b;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string python_interpreter() {
  // Debian's interpreter has the python3-matplotlib/h5py/numpy packages; a pyenv shim first on
  // PATH may not (toolchain.md P9), so the default is the absolute path.
  const char* env = std::getenv("SEGFLOW_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

struct PlotRun {
  bool ran = false;
  int status = -1;
  std::string problem;  // empty when the plotter ran and exited 0
};

PlotRun run_plotter(const fs::path& data, const fs::path& dir) {
  PlotRun out;
  const std::string py = python_interpreter();
  const fs::path script = plot_script();
  if (script.empty()) {
    out.problem = "the plotting script plot_report.py was not found (set SEGFLOW_REPORT_SCRIPT)";
    return out;
  }
  if (access(py.c_str(), X_OK) != 0) {
    out.problem = "no Python interpreter at " + py + " (install python3-matplotlib python3-h5py python3-numpy, "
                  "or set SEGFLOW_PYTHON)";
    return out;
  }
  const std::string log = (dir / "plot_log.txt").string(), s = script.string(), d = data.string(), o = dir.string();
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("MPLBACKEND=", 0) != 0) env_strings.emplace_back(*e);
  env_strings.emplace_back("MPLBACKEND=Agg");  // no display: draw to files
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<char*> argv = {const_cast<char*>(py.c_str()), const_cast<char*>(s.c_str()), const_cast<char*>(d.c_str()),
                             const_cast<char*>(o.c_str()), nullptr};
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, py.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    out.problem = "could not start " + py;
    return out;
  }
  out.ran = true;
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  for (;;) {
    const pid_t w = waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    if (w < 0) {
      out.problem = "lost the plotter process";
      return out;
    }
    if (seconds_since(t0) > kPlotTimeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      out.problem = "the plotter ran past " + std::to_string(static_cast<int>(kPlotTimeout)) + " s and was stopped";
      return out;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  out.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (out.status != 0)
    out.problem = "the plotter exited with status " + std::to_string(out.status) + " (its messages: plot_log.txt)";
  return out;
}

bool figure_exists(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0;
}

// Replaces `final_dir` by `staged` with renames only, so readers see the old or the new report.
void swap_into_place(const fs::path& staged, const fs::path& final_dir) {
  std::error_code ec;
  if (fs::exists(final_dir, ec)) {
    const fs::path old = final_dir.parent_path() / ("." + final_dir.filename().string() + ".old-" + std::to_string(getpid()));
    fs::rename(final_dir, old);
    fs::rename(staged, final_dir);
    fs::remove_all(old, ec);
  } else {
    fs::rename(staged, final_dir);
  }
}

}  // namespace

fs::path plot_script() {
  if (const char* env = std::getenv("SEGFLOW_REPORT_SCRIPT"); env && *env) return fs::exists(env) ? fs::path(env) : fs::path();
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path beside = exe.parent_path().parent_path() / "share" / "segflow" / "plot_report.py";
    if (fs::exists(beside, ec)) return beside;
  }
#ifdef SEGFLOW_REPORT_SCRIPT_SOURCE
  if (fs::exists(SEGFLOW_REPORT_SCRIPT_SOURCE, ec)) return SEGFLOW_REPORT_SCRIPT_SOURCE;
#endif
  return {};
}

ReportSummary build_report(const std::vector<fs::path>& paths, const ReportOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (paths.empty()) throw std::invalid_argument("segflow report needs at least one input file or folder");
  if (opt.output.empty()) throw std::invalid_argument("segflow report: -o DIR is required");
  const Inputs in = read_inputs(paths);  // throws for a path that does not exist
  const ReportData data = compute_report(in);
  const std::vector<FigureSpec> figs = figure_list(data, in);

  const fs::path final_dir = fs::absolute(opt.output).lexically_normal();
  fs::create_directories(final_dir.parent_path());
  const fs::path staged = final_dir.parent_path() / ("." + final_dir.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(staged);
  fs::create_directories(staged);
  try {
    PageInputs page;
    page.data = &data;
    page.inputs = &in;
    page.machine = this_machine();
    page.generated_utc = utc_now();
    page.command = opt.command;
    page.notices = in.notices;
    page.notices.insert(page.notices.end(), data.notices.begin(), data.notices.end());

    write_report_data(data, in, figs, staged / "report_data.h5");
    if (!opt.quiet) std::printf("segflow report: %zu input file(s), %zu figure(s) to draw\n", in.provenance.size(), figs.size());
    const auto t_plot = std::chrono::steady_clock::now();
    const PlotRun plot = run_plotter(staged / "report_data.h5", staged);
    page.plot_seconds = seconds_since(t_plot);
    if (!plot.problem.empty()) page.notices.push_back("Figures: " + plot.problem + ".");
    for (const FigureSpec& f : figs) {
      if (figure_exists(staged / ("fig_" + f.name + ".png"))) page.figures.push_back(f);
      else if (plot.ran) page.notices.push_back("Figure fig_" + f.name + ".png was not drawn (see plot_log.txt).");
    }
    page.seconds = seconds_since(t0) - page.plot_seconds;
    io::write_text_atomic(staged / "index.html", render_html(page));
    swap_into_place(staged, final_dir);
    ReportSummary s;
    s.index = final_dir / "index.html";
    s.figures = page.figures.size();
    s.figures_expected = figs.size();
    s.notices = page.notices;
    return s;
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staged, ec);
    throw;
  }
}

}  // namespace segflow::report
