#include "streaming.h"

#include <memory>
#include <unordered_map>

namespace aida::sumo_cli {

void StreamController(sumo::AgentController& controller, dds::StepPublisher& publisher,
                      std::function<void(const sumo::ControlledStep&)> also,
                      std::function<void(const sumo::ControllerEvent&)> also_event) {
  controller.set_event_callback([&publisher, also_event](const sumo::ControllerEvent& e) {
    if (also_event) also_event(e);
    using Kind = sumo::ControllerEvent::Kind;
    const dds::EventKind kind = e.kind == Kind::kAttach       ? dds::EventKind::kAttach
                                : e.kind == Kind::kDetach     ? dds::EventKind::kDetach
                                : e.kind == Kind::kCollision  ? dds::EventKind::kCollision
                                                              : dds::EventKind::kIntervention;
    publisher.PublishEvent(kind, e.vehicle, e.time_s, e.other, e.detail);
  });
  auto model_ids = std::make_shared<std::unordered_map<std::string, std::uint32_t>>();
  controller.set_step_callback([&controller, &publisher, model_ids, also](const sumo::ControlledStep& s) {
    if (also) also(s);
    auto id = model_ids->find(*s.model);
    if (id == model_ids->end()) {  // the model's first step: announce it
      for (const auto& [path, model] : controller.models()) {
        if (path == *s.model) id = model_ids->emplace(path, publisher.AddModel(path, *model)).first;
      }
    }
    publisher.PublishStep(*s.vehicle, id->second, s.time_s, s.observation, *s.agent, s.sampled_accel_mps2, s.commanded_accel_mps2,
                          s.realised_accel_mps2, {s.free_road || s.outside_support, s.intervened});
  });
}

}  // namespace aida::sumo_cli
