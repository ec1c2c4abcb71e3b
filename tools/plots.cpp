#include "tools/plots.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tools/launcher.hpp"
#include "tools/rounds_csv.hpp"

namespace pursuit::tools {
namespace fs = std::filesystem;
namespace {

// gnuplot draws a plot in well under a second; a minute means it hangs (a font cache, a display).
constexpr std::chrono::milliseconds kGnuplotTimeout{60000};

std::ofstream open_data(const std::string& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw SweepError(path + ": cannot write");
  return out;
}

}  // namespace

std::string run_gnuplot(const std::vector<std::string>& args, const std::string& log_path) {
  const std::string gnuplot = find_program("gnuplot");
  if (gnuplot.empty()) return "gnuplot: not found on PATH (Debian package gnuplot-nox)";
  std::vector<std::string> argv{gnuplot};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string script = args.empty() ? std::string("its input") : fs::path(args.back()).filename().string();
  try {
    const int code = run_program(argv, log_path, kGnuplotTimeout);
    const std::string see = log_path == "/dev/null" ? "" : "; see " + log_path;
    if (code == -1) {
      return "gnuplot: " + script + ": stopped after " + std::to_string(kGnuplotTimeout.count() / 1000) + " s" + see;
    }
    if (code != 0) return "gnuplot failed on " + script + " (exit " + std::to_string(code) + see + ")";
  } catch (const std::exception& e) {
    return std::string("gnuplot: ") + e.what();
  }
  return "";
}

bool plot_capture_rate(const std::string& dir) {
  const fs::path d(dir);
  if (!fs::exists(d / "capture_curve.csv")) return false;
  // The greedy evaluation at each checkpoint, with its Wilson 95% interval, from summary.json.
  const fs::path evals = d / "capture_eval.csv";
  bool have_evals = false;
  {
    nlohmann::json s;
    if (std::ifstream in(d / "summary.json"); in) s = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    std::ofstream e(evals);
    e << "checkpoint,rate,lo,hi,rounds\n";
    if (s.is_object() && s.contains("checkpoints")) {
      for (const auto& c : s["checkpoints"]) {
        if (!c.contains("eval") || c["eval"].value("rounds", 0) == 0) continue;
        const auto& ev = c["eval"];
        e << c.value("rounds", 0) << "," << exact_number(ev.value("rate", 0.0)) << ","
          << exact_number(ev["ci"][0].get<double>()) << "," << exact_number(ev["ci"][1].get<double>()) << ","
          << ev.value("rounds", 0) << "\n";
        have_evals = true;
      }
    }
  }
  const fs::path script = d / "capture_rate.gp";
  {
    std::ofstream gp(script);
    const std::string curve = (d / "capture_curve.csv").string();
    gp << "set datafile separator ','\n"
          "set terminal pngcairo size 900,500 noenhanced\n"
          "set output '" << (d / "capture_rate.png").string() << "'\n"
          "set title 'Capture rate: trailing 100 training rounds; greedy evaluation at checkpoints'\n"
          "set xlabel 'training rounds'\nset ylabel 'capture rate'\nset yrange [0:1.02]\nset grid\n"
          "set key outside below center horizontal\n"
          // The first 100 rounds average a growing window (1..100 rounds): drawn apart, and shaded.
          "set object 1 rect from graph 0, graph 0 to first 100, graph 1 behind fc rgb '#eeeeee' fs solid noborder\n"
          "plot '" << curve << "' every ::1::100 using 1:2 with lines lw 2 dt 2 lc rgb '#1565c0' title 'training (window < 100 rounds)', \\\n"
          "     '" << curve << "' every ::100 using 1:2 with lines lw 2 lc rgb '#1565c0' title 'training (last 100 rounds)'";
    if (have_evals) {
      gp << ", \\\n     '" << evals.string()
         << "' every ::1 using 1:2:3:4 with yerrorbars pt 7 ps 1.2 lc rgb '#c62828' title 'evaluation (Wilson 95%)'";
    }
    gp << "\n";
  }
  // gnuplot's own output is not kept: the run folder holds the run's files only.
  const std::string problem = run_gnuplot({script.string()}, "/dev/null");
  if (!problem.empty()) spdlog::warn("{}: no {}/capture_rate.png", problem, dir);
  return problem.empty();
}

std::string find_plots_dir(const std::string& start) {
  if (const char* env = std::getenv("PURSUIT_PLOTS_DIR")) {
    if (fs::is_regular_file(fs::path(env) / "sweep_curves.gp")) return env;
  }
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(fs::path(start), ec);
  if (ec) dir = fs::path(start);
  while (!dir.empty()) {
    if (fs::is_regular_file(dir / "tools" / "plots" / "sweep_curves.gp")) return (dir / "tools" / "plots").string();
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  return "";
}

namespace {

// gnuplot's data blocks: one per condition, separated by two blank lines (`index i`).
std::string band_value(double v, double fallback) { return format_number(std::isnan(v) ? fallback : v); }

std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

// gnuplot data of several conditions, one block each (separated by two blank lines, so `index K`
// picks condition K): starts the block of `condition` if the rows moved on to it, noting its name.
void block_for(std::ostream& dat, const std::string& condition, const char* columns, std::string* current,
               std::vector<std::string>* names) {
  if (condition == *current) return;
  if (!current->empty()) dat << "\n\n";
  *current = condition;
  names->push_back(condition);
  dat << "# " << condition << "\n# " << columns << "\n";
}

}  // namespace

std::string plot_sweep(const std::string& out_dir, const std::vector<CurvePoint>& curves,
                       const std::vector<AggregateRow>& rows, const std::string& plots_dir,
                       const std::vector<RunOutcome>& runs) {
  if (plots_dir.empty()) return "tools/plots not found (set PURSUIT_PLOTS_DIR)";
  const fs::path pdir = fs::path(out_dir) / "plots";
  std::error_code ec;
  fs::create_directories(pdir, ec);
  if (ec) return pdir.string() + ": " + ec.message();
  std::vector<std::string> names;
  {
    std::ofstream dat = open_data((pdir / "curves.dat").string());
    std::string cur;
    for (const CurvePoint& p : curves) {
      block_for(dat, p.condition, "round mean lo hi seeds", &cur, &names);
      dat << p.round << ' ' << format_number(p.rate.mean) << ' ' << band_value(p.rate.lo, p.rate.mean) << ' '
          << band_value(p.rate.hi, p.rate.mean) << ' ' << p.rate.n << '\n';
    }
  }
  // Each seed's curve, at the same rounds as the means: one block per condition (in the order of
  // `names`), its seeds separated by a blank line so gnuplot draws each as its own line.
  bool have_seeds = false;
  if (!runs.empty() && !names.empty()) {
    uint64_t max_rounds = 0;
    for (const RunOutcome& r : runs) max_rounds = std::max<uint64_t>(max_rounds, r.train_captured.size());
    const uint32_t step = default_curve_step(max_rounds);
    std::ofstream dat = open_data((pdir / "seeds.dat").string());
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (c > 0) dat << "\n\n";
      dat << "# " << names[c] << "\n# round rate (one line per seed)\n";
      bool any = false;
      for (const RunOutcome& r : runs) {
        if (r.condition != names[c] || r.exit_code != 0 || !r.error.empty()) continue;
        if (any) dat << "\n";
        for (const CurvePoint& p : capture_curves({r}, 100, step)) dat << p.round << ' ' << format_number(p.rate.mean) << '\n';
        any = true;
      }
      if (!any) dat << "0 NaN\n";  // keeps the block, so the indices stay the conditions'
      have_seeds = have_seeds || any;
    }
  }
  std::vector<std::string> cp_names;
  {
    std::ofstream dat = open_data((pdir / "checkpoints.dat").string());
    std::string cur;
    for (const AggregateRow& r : rows) {
      block_for(dat, r.condition, "checkpoint eval_mean eval_lo eval_hi train_mean train_lo train_hi", &cur, &cp_names);
      dat << r.checkpoint << ' ' << band_value(r.eval.mean, -1) << ' ' << band_value(r.eval.lo, r.eval.mean) << ' '
          << band_value(r.eval.hi, r.eval.mean) << ' ' << band_value(r.train.mean, -1) << ' '
          << band_value(r.train.lo, r.train.mean) << ' ' << band_value(r.train.hi, r.train.mean) << '\n';
    }
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : " ") + x;
    return s;
  };
  const std::string log = (pdir / "gnuplot.log").string();
  std::string problems;
  if (!names.empty()) {
    const std::string vars = "datafile=" + gp_quote((pdir / "curves.dat").string()) +
                             "; outfile=" + gp_quote((fs::path(out_dir) / "capture_rate.png").string()) +
                             "; names=" + gp_quote(join(names)) +
                             (have_seeds ? "; seedsfile=" + gp_quote((pdir / "seeds.dat").string()) : std::string());
    const std::string p = run_gnuplot({"-e", vars, (fs::path(plots_dir) / "sweep_curves.gp").string()}, log);
    if (!p.empty()) problems += p + "; ";
  }
  if (!cp_names.empty()) {
    const std::string vars = "datafile=" + gp_quote((pdir / "checkpoints.dat").string()) +
                             "; outfile=" + gp_quote((fs::path(out_dir) / "checkpoints.png").string()) +
                             "; names=" + gp_quote(join(cp_names));
    const std::string p = run_gnuplot({"-e", vars, (fs::path(plots_dir) / "sweep_checkpoints.gp").string()}, log);
    if (!p.empty()) problems += p + "; ";
  }
  return problems;
}

}  // namespace pursuit::tools
