#include "tools/view/script.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pipeline/api.hpp"
#include "techniques/frame/settings.hpp"

namespace onyx::view {
namespace {

struct Verb {
  const char* name;
  int min_args, max_args;
  const char* usage;
};

constexpr Verb kVerbs[] = {
    {"set", 1, 1, "set KEY=VALUE"},
    {"hw", 1, 1, "hw KEY=VALUE"},
    {"camera", 1, 1, "camera N"},
    {"key", 1, 2, "key K [N]"},
    {"drag", 5, 6, "drag left|right|middle X0 Y0 X1 Y1 [STEPS]"},
    {"scroll", 1, 1, "scroll N"},
    {"wait", 0, 0, "wait"},
    {"pause", 0, 0, "pause"},
    {"resume", 0, 0, "resume"},
    {"pass", 1, 1, "pass N"},
    {"buffer", 1, 1, "buffer color|depth0|depth1|depth2|depth3|stencil|accum"},
    {"pixel", 2, 2, "pixel X Y"},
    {"screenshot", 1, 1, "screenshot PATH.png"},
    {"window", 1, 1, "window PATH.png"},
    {"command", 1, 1, "command PATH"},
    {"stats", 1, 1, "stats PATH.json"},
    {"quit", 0, 0, "quit"},
};

constexpr const char* kKeys[] = {"w", "a", "s", "d", "q", "e", "c", "p", "m", "left", "right"};
constexpr const char* kBuffers[] = {"color", "depth0", "depth1", "depth2", "depth3", "stencil", "accum"};

bool number(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(out);
}

bool integer(const std::string& s, double& out) { return number(s, out) && out == std::floor(out); }

template <size_t N>
bool one_of(const std::string& s, const char* const (&list)[N]) {
  for (const char* w : list)
    if (s == w) return true;
  return false;
}

template <size_t N>
std::string listing(const char* const (&list)[N]) {
  std::string out;
  for (size_t i = 0; i < N; ++i) out += (i ? (i + 1 == N ? " or " : ", ") : "") + std::string(list[i]);
  return out;
}

}  // namespace

std::vector<Action> parse_script(std::istream& in, const std::string& file) {
  std::vector<Action> out;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    const std::string where = file + ":" + std::to_string(line);
    auto fail = [&](const std::string& msg) { throw Error(where + ": " + msg); };
    const size_t hash = text.find('#');
    if (hash != std::string::npos) text.erase(hash);
    std::istringstream words(text);
    Action a;
    a.line = line;
    a.where = where;
    if (!(words >> a.verb)) continue;
    for (std::string w; words >> w;) a.args.push_back(w);
    const Verb* verb = nullptr;
    for (const Verb& v : kVerbs)
      if (a.verb == v.name) verb = &v;
    if (!verb) {
      std::string all;
      for (const Verb& v : kVerbs) all += (all.empty() ? "" : ", ") + std::string(v.name);
      fail("unknown action '" + a.verb + "' (the actions: " + all + ")");
    }
    const int n = static_cast<int>(a.args.size());
    if (n < verb->min_args || n > verb->max_args) fail("expected '" + std::string(verb->usage) + "'");
    auto numeric = [&](size_t from, bool whole) {
      for (size_t i = from; i < a.args.size(); ++i) {
        double x = 0.0;
        if (!(whole ? integer(a.args[i], x) : number(a.args[i], x)))
          fail("'" + a.args[i] + "' is not " + (whole ? "an integer" : "a number") + " (expected '" +
               std::string(verb->usage) + "')");
        a.numbers.push_back(x);
      }
    };
    if (a.verb == "set" || a.verb == "hw") {
      const size_t eq = a.args[0].find('=');
      if (eq == std::string::npos) fail("expected '" + std::string(verb->usage) + "', got '" + a.args[0] + "'");
      const std::string key = a.args[0].substr(0, eq), value = a.args[0].substr(eq + 1);
      a.args = {key, value};
      try {
        if (a.verb == "set") {
          const Setting* s = find_setting(key);
          if (!s) throw Error("unknown setting '" + key + "' (onyx settings lists them)");
          const std::string why = setting_not_read(key, kReadByScenes);
          if (!why.empty()) throw Error(why);
          RenderSettings trial;
          if (!value.empty()) apply_setting(trial, key, value);
        } else {
          HardwareConfig trial;
          if (key == "width" || key == "height")
            throw Error("the image size is onyx view's --width/--height, not a hw key here");
          if (value.empty()) {  // unpinning: the key must be one
            const std::vector<std::string> keys = HardwareConfig::keys();
            if (std::find(keys.begin(), keys.end(), key) == keys.end()) trial.set(key, "0");  // the unknown-key error
          } else {
            trial.set(key, value);
            trial.validate();
          }
        }
      } catch (const Error& e) {
        fail(e.what());
      }
    } else if (a.verb == "camera" || a.verb == "scroll" || a.verb == "pass") {
      numeric(0, true);
      if (a.verb != "scroll" && a.numbers[0] < 0) fail("'" + a.args[0] + "' must be 0 or more");
    } else if (a.verb == "key") {
      if (!one_of(a.args[0], kKeys)) fail("unknown key '" + a.args[0] + "' (the keys: " + listing(kKeys) + ")");
      numeric(1, true);
      if (!a.numbers.empty() && (a.numbers[0] < 1 || a.numbers[0] > 10000))
        fail("the count must be 1..10000, got '" + a.args[1] + "'");
    } else if (a.verb == "drag") {
      if (a.args[0] != "left" && a.args[0] != "right" && a.args[0] != "middle")
        fail("the button must be left, right or middle, got '" + a.args[0] + "'");
      numeric(1, false);
      if (a.numbers.size() == 5 &&
          (a.numbers[4] < 1 || a.numbers[4] > 10000 || a.numbers[4] != std::floor(a.numbers[4])))
        fail("STEPS must be an integer 1..10000, got '" + a.args[5] + "'");
    } else if (a.verb == "pixel") {
      numeric(0, true);
      if (a.numbers[0] < 0 || a.numbers[1] < 0) fail("the pixel must be inside the image (0 or more)");
    } else if (a.verb == "buffer") {
      if (!one_of(a.args[0], kBuffers))
        fail("unknown buffer '" + a.args[0] + "' (the buffers: " + listing(kBuffers) + ")");
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace onyx::view
