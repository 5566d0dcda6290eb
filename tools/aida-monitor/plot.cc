// `aida-monitor plot`: one vehicle's recorded stream as the paper's heat maps (Figs. 8, 9): observations
// over time, pi(a|b_t) with actions sorted by their mean, and b_t(s). Writes the data and gnuplot script
// beside the PNG (<out>.dat / <out>.gp) and renders it with gnuplot.
#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "recorded_series.h"

namespace aida::monitor {
namespace fs = std::filesystem;

int RunPlot(const std::string& record, const std::string& vehicle, const std::string& out) {
  const RecordedSeries recorded = ReadRecordedSeries(record, vehicle);
  const tools::BeliefSeries& series = recorded.series;
  tools::HeatMapStyle style;
  style.action_means_mps2 = recorded.action_means_mps2;
  style.title = fmt::format("vehicle {} ({} steps)", vehicle, series.t_s.size());
  const std::string base = fs::path(out).replace_extension("").string();
  const std::string plot = tools::WriteBeliefHeatMaps(series, style, base);
  WriteFileAtomically(base + ".gp", [&](std::ostream& os) {
    os << "set terminal pngcairo size 1300,900 font 'DejaVu Sans,10'\n" << fmt::format("set output '{}'\n", TemporaryPathFor(out).string()) << plot
       << "unset output\n";
  });
  const std::string command = "gnuplot '" + base + ".gp' > '" + base + ".gnuplot.log' 2>&1";
  if (std::system(command.c_str()) != 0) throw InputError({base + ".gp", 0, ""}, "gnuplot failed, see " + base + ".gnuplot.log");
  fs::rename(TemporaryPathFor(out), out);
  fmt::print("aida-monitor plot: {} steps of {} -> {}\n", series.t_s.size(), vehicle, out);
  return kExitOk;
}

}  // namespace aida::monitor
