// onyx view --script FILE: the actions of a scripted session (tests, demos, measurements), one
// per line; '#' starts a comment. Every line is checked before the window opens: a bad one is
// an error naming FILE:LINE and what the line should be.
//
//   set KEY=VALUE          a --set key (an empty VALUE: back to the default)
//   hw KEY=VALUE           pin a hardware key (--hw; an empty VALUE: unpin)
//   camera N               look through the scene's camera N (navigation restarts there)
//   key K [N]              press key K N times (default 1): w a s d q e walk, c toggles dragging
//                          the clipping surface, p pauses or resumes, m meters the exposure
//                          again, left/right step passes
//   drag BUTTON X0 Y0 X1 Y1 [STEPS]   a drag over the image (pixels from its top left): BUTTON
//                          left orbits (or moves the clipping surface with c), right looks
//                          around, middle pans; STEPS motion events (default 8)
//   scroll N               N wheel clicks (negative: away)
//   wait                   until the frame has every sample (converged), or its passes listed
//   pause | resume         the pass browser on the current frame, or back to the live frame
//   pass N                 step the pass browser to pass N (pausing first)
//   buffer NAME            what the image area shows while paused: color, depth0..depth3,
//                          stencil or accum
//   pixel X Y              the pixel inspector's pixel (from the image's top left)
//   screenshot PATH        the image area, read back from the window, as PNG
//   window PATH            the whole window (image and panels) as PNG
//   command PATH           onyx render's arguments for the picture shown, one per line
//   stats PATH             JSON: the frames shown, their times, the last change's latency
//   quit
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace onyx::view {

struct Action {
  std::string verb;               // the first word
  std::vector<std::string> args;  // the rest (set's KEY=VALUE split into KEY and VALUE)
  std::vector<double> numbers;    // the numeric arguments, parsed
  int line = 0;
  std::string where;  // "FILE:LINE"
};

// Parses and checks every line (verbs, argument counts and numbers, set's key and value, hw's
// key and value); throws onyx::Error "FILE:LINE: ..." at the first bad one.
std::vector<Action> parse_script(std::istream& in, const std::string& file);

}  // namespace onyx::view
