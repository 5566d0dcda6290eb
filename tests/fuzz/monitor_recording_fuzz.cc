// A monitor recording (`aida-monitor record`): steps.csv and models.json (the input's two parts), read as
// `aida-monitor plot` reads them for the first vehicle in the file, and its heat-map data written.
#include "core/csv_table.h"
#include "fuzz_input.h"
#include "recorded_series.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = aida::fuzz::SplitParts(aida::fuzz::AsText(data, size), 2);
  return aida::fuzz::Guarded([&] {
    aida::fuzz::WriteScratch("steps.csv", parts[0]);
    aida::fuzz::WriteScratch("models.json", parts[1]);
    const aida::CsvTable steps = aida::CsvTable::Read(aida::fuzz::ScratchDir() / "steps.csv");
    if (steps.num_rows() == 0) return;
    const std::string vehicle = steps.Text(0, steps.Column("vehicle"));
    const aida::monitor::RecordedSeries recorded = aida::monitor::ReadRecordedSeries(aida::fuzz::ScratchDir(), vehicle);
    aida::tools::HeatMapStyle style;
    style.action_means_mps2 = recorded.action_means_mps2;
    aida::tools::WriteBeliefHeatMaps(recorded.series, style, (aida::fuzz::ScratchDir() / "plot").string());
  });
}
