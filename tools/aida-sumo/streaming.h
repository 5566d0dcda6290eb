// Connects the agent controller to the DDS publisher: every reported agent step, each model on its first
// step (ModelInfo), and the controller's attach/detach/collision/intervention events.
#pragma once

#include <functional>

#include "dds/dds_publisher.h"
#include "sumo/agent_controller.h"

namespace aida::sumo_cli {

// Installs the controller's step and event callbacks; `also` and `also_event` (optional) are called on
// every step and event too (e.g. FCD output). `publisher` must outlive the controller's use.
void StreamController(sumo::AgentController& controller, dds::StepPublisher& publisher,
                      std::function<void(const sumo::ControlledStep&)> also = {},
                      std::function<void(const sumo::ControllerEvent&)> also_event = {});

}  // namespace aida::sumo_cli
