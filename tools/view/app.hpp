// onyx view's window (tools/view/app.cpp): SDL2 and Dear ImGui over a Session.
#pragma once

#include <vector>

#include "tools/view/script.hpp"
#include "tools/view/session.hpp"

namespace onyx::view {

// Opens the window and runs until it is closed (or, scripted, until the script ends or quits).
// Throws onyx::Error when no window can be opened (no display) and for a script action that
// fails (FILE:LINE: ...).
int run_app(Session& session, std::vector<Action> script, bool scripted);

}  // namespace onyx::view
