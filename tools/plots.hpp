#pragma once
// The plots, in one place: every gnuplot call of the tools. gnuplot runs as a program with its
// arguments (no shell, so no quoting of paths); a machine without it gets a warning and the CSV
// files, never a failed run.

#include <string>
#include <vector>

#include "tools/sweep.hpp"

namespace pursuit::tools {

/// Runs gnuplot (found on $PATH) with `args`, its output appended to `log_path`, for at most a
/// minute; returns "" or one line saying why it drew nothing (not installed, failed, too slow).
std::string run_gnuplot(const std::vector<std::string>& args, const std::string& log_path);
/// Draws capture_rate.png in the run folder `dir` (capture_curve.csv and the evaluations of its
/// summary.json) with gnuplot; returns false, after a warning, if it could not.
bool plot_capture_rate(const std::string& dir);
/// Draws OUT/capture_rate.png (curves with bands, and with `runs` each seed's curve thin beneath
/// its condition's mean) and OUT/checkpoints.png (eval rate per checkpoint) with the gnuplot
/// scripts in `plots_dir`; returns "" or why it could not.
std::string plot_sweep(const std::string& out_dir, const std::vector<CurvePoint>& curves,
                       const std::vector<AggregateRow>& rows, const std::string& plots_dir,
                       const std::vector<RunOutcome>& runs = {});
/// Where tools/plots/*.gp are: $PURSUIT_PLOTS_DIR, else the first tools/plots found walking up
/// from `start` (build folders live inside the source tree); "" if none.
std::string find_plots_dir(const std::string& start);

}  // namespace pursuit::tools
