#include "gui_view.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.h"

namespace aida::sumo_cli {
namespace {


Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  const auto lerp = [t](int x, int y) { return static_cast<int>(std::lround(x + (y - x) * t)); };
  return {lerp(a.r, b.r), lerp(a.g, b.g), lerp(a.b, b.b)};
}

// H(b) / log S of a belief (0 when there is none: BC and IDM agents have no belief).
double NormalisedEntropy(const Eigen::VectorXd& b) {
  if (b.size() < 2) return 0;
  double h = 0;
  for (Eigen::Index s = 0; s < b.size(); ++s) h -= b[s] > 0 ? b[s] * std::log(b[s]) : 0.0;
  return h / std::log(static_cast<double>(b.size()));
}

}  // namespace

ColourBy ParseColourBy(const std::string& text) {
  if (text == "model") return ColourBy::kModel;
  if (text == "belief-entropy") return ColourBy::kBeliefEntropy;
  if (text == "action") return ColourBy::kAction;
  throw InputError({"--colour-by", 0, text}, "expected model, belief-entropy or action");
}

Rgb ModelColour(int index) {
  static const Rgb kPalette[] = {{228, 26, 28}, {55, 126, 184}, {77, 175, 74}, {152, 78, 163}, {255, 127, 0}, {166, 86, 40}};
  return kPalette[static_cast<std::size_t>(index) % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

Rgb EntropyColour(double normalised_entropy) { return Mix({8, 48, 107}, {255, 220, 0}, normalised_entropy); }

Rgb ActionColour(double accel_mps2) {
  const Rgb white{245, 245, 245};
  return accel_mps2 < 0 ? Mix(white, {200, 0, 0}, -accel_mps2 / 3.0) : Mix(white, {0, 160, 0}, accel_mps2 / 1.5);
}

GuiView::GuiView(sumo::SumoSession& session, GuiOptions options) : session_(session), options_(std::move(options)) {
  if (options_.screenshot_every_s > 0) std::filesystem::create_directories(options_.screenshot_dir);
}

void GuiView::OnStep(const sumo::ControlledStep& s) {
  auto [it, added] = model_index_.emplace(*s.model, static_cast<int>(model_index_.size()));
  if (added && options_.colour_by == ColourBy::kModel) {
    const Rgb c = ModelColour(it->second);
    fmt::print("  gui: {} drives the vehicles coloured rgb({}, {}, {})\n", std::filesystem::path(*s.model).stem().string(), c.r, c.g, c.b);
  }
  const Eigen::VectorXd& belief = s.agent->Belief();
  const double entropy = NormalisedEntropy(belief);
  Rgb c;
  switch (options_.colour_by) {
    case ColourBy::kModel: c = ModelColour(it->second); break;
    case ColourBy::kBeliefEntropy: c = EntropyColour(entropy); break;
    case ColourBy::kAction: c = ActionColour(s.sampled_accel_mps2); break;
  }
  const std::string& id = *s.vehicle;
  session_.SetColor(id, c.r, c.g, c.b);
  session_.SetParameter(id, "aida.model", std::filesystem::path(*s.model).stem().string());
  session_.SetParameter(id, "aida.action_mps2", fmt::format("{:.3f}", s.sampled_accel_mps2));
  if (belief.size() > 0) {
    Eigen::Index map_state = 0;
    belief.maxCoeff(&map_state);
    session_.SetParameter(id, "aida.belief_entropy", fmt::format("{:.3f}", entropy));
    session_.SetParameter(id, "aida.map_state", std::to_string(map_state));
  }
}

void GuiView::AfterStep(double time_s) {
  if (!zoomed_ && options_.zoom_percent > 0) {
    session_.SetGuiZoom(options_.zoom_percent);
    zoomed_ = true;
  }
  if (!tracking_ && !options_.track_vehicle.empty()) {
    const std::vector<std::string> ids = session_.VehicleIds();
    if (std::find(ids.begin(), ids.end(), options_.track_vehicle) != ids.end()) {
      session_.TrackInGui(options_.track_vehicle);
      tracking_ = true;
    }
  }
  if (options_.screenshot_every_s > 0 && time_s + 1e-9 >= next_screenshot_s_) {
    const std::string file = (std::filesystem::path(options_.screenshot_dir) / fmt::format("t{:08.1f}.{}", time_s, options_.screenshot_format)).string();
    session_.Screenshot(file);
    ++screenshots_;
    next_screenshot_s_ = time_s + options_.screenshot_every_s;
  }
}

}  // namespace aida::sumo_cli
