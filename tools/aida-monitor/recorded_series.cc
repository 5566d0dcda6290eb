#include "recorded_series.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/csv_table.h"
#include "core/error.h"
#include "core/json_file.h"

namespace aida::monitor {
namespace fs = std::filesystem;

namespace {

// The space-separated probabilities of one recorded field; a token that is not a finite number in [0, 1]
// (nan, inf, garbage) is an InputError naming the file, line and field. Empty is allowed: models without a
// belief (BC) or an action distribution (IDM) record none.
std::vector<double> Probabilities(const std::string& joined, const fs::path& file, std::size_t row, const char* field) {
  std::vector<double> v;
  std::istringstream in(joined);
  for (std::string token; in >> token;) {
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !(x >= 0 && x <= 1 + 1e-9)) {
      throw InputError({file.string(), static_cast<long>(row) + 2, field}, "'" + token + "' is not a probability");
    }
    v.push_back(x);
  }
  return v;
}

// The action means of the model `model_id` listed in models.json (an array of model_info objects).
std::vector<double> ActionMeansOf(const nlohmann::json& models, double model_id, const fs::path& file) {
  if (!models.is_array()) throw InputError({file.string(), 0, ""}, "expected an array of models");
  for (const nlohmann::json& m : models) {
    const auto id = m.is_object() ? m.find("model_id") : m.end();
    if (id == m.end() || !id->is_number()) throw InputError({file.string(), 0, "model_id"}, "every model needs a numeric model_id");
    if (id->get<double>() != model_id) continue;
    const auto means = m.find("action_means_mps2");
    if (means == m.end() || !means->is_array()) throw InputError({file.string(), 0, "action_means_mps2"}, "expected an array of numbers");
    std::vector<double> out;
    for (const nlohmann::json& x : *means) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) throw InputError({file.string(), 0, "action_means_mps2"}, "expected finite numbers");
      out.push_back(x.get<double>());
    }
    return out;
  }
  return {};
}

}  // namespace

RecordedSeries ReadRecordedSeries(const fs::path& record, const std::string& vehicle) {
  const fs::path steps_path = record / "steps.csv";
  const fs::path models_path = record / "models.json";
  const CsvTable steps = CsvTable::Read(steps_path);
  const nlohmann::json models = ReadJsonFile(models_path);
  const std::size_t cv = steps.Column("vehicle"), ct = steps.Column("sim_time_ms"), cm = steps.Column("model_id"), cb = steps.Column("belief"),
                    cp = steps.Column("action_probabilities"), cg = steps.Column("gap_m"), cd = steps.Column("rel_speed_mps"),
                    ci = steps.Column("tau_inv_per_s"), ca = steps.Column("commanded_accel_mps2");
  RecordedSeries out;
  tools::BeliefSeries& series = out.series;
  for (std::size_t i = 0; i < steps.num_rows(); ++i) {
    if (steps.Text(i, cv) != vehicle) continue;
    if (series.t_s.empty()) out.action_means_mps2 = ActionMeansOf(models, steps.Number(i, cm), models_path);
    series.t_s.push_back(steps.Number(i, ct) / 1000.0);
    series.gap_m.push_back(steps.Number(i, cg));
    series.rel_speed_mps.push_back(steps.Number(i, cd));
    series.tau_inv_per_s.push_back(steps.Number(i, ci));
    series.accel_mps2.push_back(steps.Number(i, ca));
    series.belief.push_back(Probabilities(steps.Text(i, cb), steps_path, i, "belief"));
    series.policy.push_back(Probabilities(steps.Text(i, cp), steps_path, i, "action_probabilities"));
  }
  if (series.t_s.empty()) throw InputError({steps_path.string(), 0, "vehicle"}, "no samples of vehicle '" + vehicle + "'");
  return out;
}

}  // namespace aida::monitor
