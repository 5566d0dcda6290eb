// What a model-driven run shows in sumo-gui (`aida-sumo run --gui`): model-driven vehicles coloured by
// model, by the agent's belief entropy or by its action, the agent's state in each vehicle's parameter
// dialog, a tracked vehicle, and screenshots at a fixed simulated-time interval. Only GUI runs use it;
// nothing here changes what the agents do, so a GUI run's trajectories equal the headless run's.
#pragma once

#include <map>
#include <string>

#include "sumo/agent_controller.h"
#include "sumo/sumo_session.h"

namespace aida::sumo_cli {

enum class ColourBy { kModel, kBeliefEntropy, kAction };

// "model" | "belief-entropy" | "action"; throws InputError naming --colour-by otherwise.
ColourBy ParseColourBy(const std::string& text);

struct GuiOptions {
  ColourBy colour_by = ColourBy::kModel;
  std::string track_vehicle;        // follow this vehicle once it exists (empty: none)
  double zoom_percent = 0;          // > 0: sumo-gui's zoom (100: the whole network)
  double screenshot_every_s = 0;    // > 0: a screenshot every this many simulated seconds
  std::string screenshot_dir;
  std::string screenshot_format = "png";  // file extension: sumo-gui picks the image format by it
};

struct Rgb {
  int r = 0, g = 0, b = 0;
};

// The colour of model number `index` (in the order models first drive), from a fixed palette.
Rgb ModelColour(int index);
// Certain (entropy 0) dark blue to uniform (1) yellow; `normalised_entropy` = H(b) / log S in [0, 1].
Rgb EntropyColour(double normalised_entropy);
// Braking red, 0 white, accelerating green, saturating at -3 and +1.5 m/s^2.
Rgb ActionColour(double accel_mps2);

class GuiView {
 public:
  // `session` is a GUI session (SumoSession(args, true)) that outlives the view.
  GuiView(sumo::SumoSession& session, GuiOptions options);
  // Per controlled vehicle and step: its colour and the parameters aida.model, aida.action_mps2,
  // aida.belief_entropy and aida.map_state in sumo-gui's parameter dialog.
  void OnStep(const sumo::ControlledStep& s);
  // After each simulation step: start tracking, take the screenshot that is due.
  void AfterStep(double time_s);
  int screenshots() const { return screenshots_; }

 private:
  sumo::SumoSession& session_;
  GuiOptions options_;
  std::map<std::string, int> model_index_;  // model file -> colour index, as first seen
  double next_screenshot_s_ = 0;
  int screenshots_ = 0;
  bool tracking_ = false, zoomed_ = false;
};

}  // namespace aida::sumo_cli
