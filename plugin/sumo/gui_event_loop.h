#pragma once
// sumo-gui's event loop (FOX), seen from outside its thread.

namespace aida::sumo {

// Marks the FOX application's running event loop (and any nested one) done, as libsumo's GUI close does:
// FXApp::stop. The loop returns once it next wakes (select_waker.h). Does nothing when no FOX application
// exists (without the GUI).
void StopGuiEventLoop();

}  // namespace aida::sumo
