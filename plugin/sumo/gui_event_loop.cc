#include "sumo/gui_event_loop.h"

#include <fx.h>

namespace aida::sumo {

void StopGuiEventLoop() {
  if (FX::FXApp* app = FX::FXApp::instance()) app->stop();
}

}  // namespace aida::sumo
