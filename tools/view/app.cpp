// onyx view: the window. SDL2 makes it and its OpenGL context, Dear ImGui draws the panels
// (docs/decisions.md, "The viewer"); the image area shows onyx's colour buffer (or, paused, a
// buffer after one pass) as a texture drawn 1:1 with nearest filtering, so the window's pixels
// are the buffer's 8-bit picture. Everything the frame draws is onyx's pipeline, on the
// Session's worker thread.
#include "tools/view/app.hpp"

#include <SDL.h>
#include <SDL_opengl.h>
#include <backends/imgui_impl_opengl2.h>
#include <backends/imgui_impl_sdl.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "io/output_file.hpp"
#include "io/stats_json.hpp"

namespace onyx::view {
namespace {

constexpr int kPanelWidth = 460;
constexpr int kMinWindowHeight = 720;

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

enum class Shown { Color, Depth0, Depth1, Depth2, Depth3, Stencil, Accum };
constexpr const char* kShownNames[] = {"color", "depth0", "depth1", "depth2", "depth3", "stencil", "accum"};

Shown shown_of(const std::string& name) {
  for (int i = 0; i < 7; ++i)
    if (name == kShownNames[i]) return static_cast<Shown>(i);
  return Shown::Color;
}

std::vector<std::string> split_bar(const std::string& values) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : values) {
    if (c == '|') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

class App {
 public:
  App(Session& s, std::vector<Action> script, bool scripted) : s_(s), script_(std::move(script)), scripted_(scripted) {}
  int run();

 private:
  void open_window();
  void close_window();
  void upload(const Picture& pic);
  void handle_event(const SDL_Event& e);
  void take_results();
  bool step_script();  // false: quit
  void run_action(const Action& a);
  void draw_ui();
  void draw_frame_tab();
  void draw_exposure();
  void draw_settings_tab();
  void draw_hardware_tab();
  void draw_passes_tab();
  void select_pass(int ordinal);
  void show_pass_buffer();
  const Picture* shown_picture() const;  // the paused pass's picture of `shown_`, or null (no such buffer)
  void resume();                         // back to the live frame from the pass browser
  bool in_image(int x, int y) const { return x >= 0 && y >= 0 && x < s_.width() && y < s_.height(); }
  void screenshot(const std::string& path, bool whole);
  [[noreturn]] void script_error(const Action& a, const std::string& msg);
  void changed() { change_at_ = now_ms(), latency_pending_ = true; }

  Session& s_;
  std::vector<Action> script_;
  bool scripted_;
  size_t next_ = 0;
  bool waiting_ = false;
  const Action* waiting_on_ = nullptr;

  SDL_Window* window_ = nullptr;
  SDL_GLContext gl_ = nullptr;
  GLuint texture_ = 0;
  int window_w_ = 0, window_h_ = 0;

  std::optional<FrameResult> frame_;  // the newest picture of the live frame
  Figures figures_;                   // of the last complete frame
  std::string frame_error_;
  std::optional<PausedFrame> paused_;
  int pass_ = -1, requested_pass_ = -1;
  std::optional<PassPictures> pictures_;
  Shown shown_ = Shown::Color;
  int pixel_x_ = -1, pixel_y_ = -1;  // window coordinates from the top left
  bool pixel_requested_ = false;
  std::vector<PixelValues> pixel_;
  bool clip_drag_ = false;
  bool overlay_ = true;
  int drag_button_ = 0;
  int drag_x_ = 0, drag_y_ = 0, press_x_ = 0, press_y_ = 0;
  bool dragged_ = false;
  std::map<std::string, std::string> edits_, edit_errors_;
  std::string hw_error_;

  // Timing: the first picture of each job (one sample), and the latency of the last change.
  uint64_t timed_job_ = 0;
  std::vector<double> frame_ms_;
  std::vector<float> frame_exposures_;  // the exposure of each job's first picture
  double change_at_ = 0.0, latency_ms_ = -1.0;
  bool latency_pending_ = false;
  int frames_shown_ = 0;
  std::string screenshot_path_;
  bool screenshot_whole_ = false;
  bool passes_shown_ = false;
};

[[noreturn]] void App::script_error(const Action& a, const std::string& msg) {
  close_window();
  throw Error(a.where + ": " + msg);
}

void App::open_window() {
  if (SDL_Init(SDL_INIT_VIDEO) != 0)
    throw Error(std::string("cannot open a window: ") + SDL_GetError() +
                " (onyx view needs a display: set DISPLAY, or run it under xvfb-run -a -s '-screen 0 1600x1200x24')");
  SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
  SDL_GL_SetAttribute(SDL_GL_RED_SIZE, 8);
  SDL_GL_SetAttribute(SDL_GL_GREEN_SIZE, 8);
  SDL_GL_SetAttribute(SDL_GL_BLUE_SIZE, 8);
  window_w_ = s_.width() + kPanelWidth;
  window_h_ = std::max(s_.height(), kMinWindowHeight);
  const std::string title = "onyx view: " + s_.options().scene;
  window_ = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, window_w_, window_h_,
                             SDL_WINDOW_OPENGL | SDL_WINDOW_SHOWN);
  if (!window_) {
    const std::string err = SDL_GetError();
    SDL_Quit();
    throw Error("cannot open a " + std::to_string(window_w_) + "x" + std::to_string(window_h_) + " window: " + err);
  }
  gl_ = SDL_GL_CreateContext(window_);
  if (!gl_) {
    const std::string err = SDL_GetError();
    SDL_DestroyWindow(window_);
    SDL_Quit();
    throw Error("cannot make an OpenGL context for the window: " + err);
  }
  SDL_GL_MakeCurrent(window_, gl_);
  SDL_GL_SetSwapInterval(scripted_ ? 0 : 1);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini written beside the user's files
  ImGui::StyleColorsDark();
  ImGui_ImplSDL2_InitForOpenGL(window_, gl_);
  ImGui_ImplOpenGL2_Init();
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  Picture black{s_.width(), s_.height(), std::vector<uint8_t>(static_cast<size_t>(s_.width()) * s_.height() * 3)};
  upload(black);
}

void App::close_window() {
  if (!window_) return;
  glDeleteTextures(1, &texture_);
  ImGui_ImplOpenGL2_Shutdown();
  ImGui_ImplSDL2_Shutdown();
  ImGui::DestroyContext();
  SDL_GL_DeleteContext(gl_);
  SDL_DestroyWindow(window_);
  SDL_Quit();
  window_ = nullptr;
}

void App::upload(const Picture& pic) {
  if (pic.width != s_.width() || pic.height != s_.height()) return;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, pic.width, pic.height, 0, GL_RGB, GL_UNSIGNED_BYTE, pic.rgb.data());
}

void App::screenshot(const std::string& path, bool whole) {
  // The image area of the back buffer, just drawn (or the whole window): rows bottom to top, as a
  // Picture holds them.
  const int w = whole ? window_w_ : s_.width(), h = whole ? window_h_ : s_.height();
  Picture pic{w, h, std::vector<uint8_t>(static_cast<size_t>(w) * h * 3)};
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, window_h_ - h, w, h, GL_RGB, GL_UNSIGNED_BYTE, pic.rgb.data());
  OutputFiles out;
  out.declare(path, "screenshot");
  write_picture(out, path, pic);
  out.commit();
}

// ---- input ----

void App::handle_event(const SDL_Event& e) {
  ImGuiIO& io = ImGui::GetIO();
  Navigator& nav = s_.navigator();
  switch (e.type) {
    case SDL_MOUSEBUTTONDOWN:
      if (io.WantCaptureMouse || !in_image(e.button.x, e.button.y)) break;
      drag_button_ = e.button.button;
      drag_x_ = press_x_ = e.button.x;
      drag_y_ = press_y_ = e.button.y;
      dragged_ = false;
      break;
    case SDL_MOUSEBUTTONUP:
      if (drag_button_ == SDL_BUTTON_LEFT && !dragged_ && s_.paused() && in_image(e.button.x, e.button.y)) {
        pixel_x_ = e.button.x, pixel_y_ = e.button.y;
        s_.request_pixel(pixel_x_, s_.height() - 1 - pixel_y_);
        pixel_requested_ = true;
      }
      drag_button_ = 0;
      break;
    case SDL_MOUSEMOTION: {
      if (!drag_button_ || s_.paused()) break;
      const int dx = e.motion.x - drag_x_, dy = e.motion.y - drag_y_;
      drag_x_ = e.motion.x, drag_y_ = e.motion.y;
      if (dx == 0 && dy == 0) break;
      dragged_ = true;
      if (drag_button_ == SDL_BUTTON_LEFT && clip_drag_ && s_.has_clip_surface()) {
        s_.move_clip_surface(dx, dy);
      } else {
        if (drag_button_ == SDL_BUTTON_LEFT) nav.orbit(dx, dy);
        else if (drag_button_ == SDL_BUTTON_RIGHT) nav.look(dx, dy);
        else nav.pan(dx, dy, s_.fov_degrees(), s_.height());
        s_.camera_moved();
      }
      changed();
      break;
    }
    case SDL_MOUSEWHEEL:
      if (io.WantCaptureMouse || s_.paused()) break;
      nav.zoom(e.wheel.y);
      s_.camera_moved();
      changed();
      break;
    case SDL_KEYDOWN: {
      if (io.WantCaptureKeyboard) break;
      const SDL_Keycode k = e.key.keysym.sym;
      double f = 0, r = 0, u = 0;
      if (k == SDLK_w) f = 1;
      else if (k == SDLK_s) f = -1;
      else if (k == SDLK_d) r = 1;
      else if (k == SDLK_a) r = -1;
      else if (k == SDLK_e) u = 1;
      else if (k == SDLK_q) u = -1;
      else if (k == SDLK_c) clip_drag_ = !clip_drag_;
      else if (k == SDLK_h) overlay_ = !overlay_;
      else if (k == SDLK_m && !s_.paused()) changed(), s_.meter_again();  // the latency counts the meter
      else if (k == SDLK_p) {
        if (s_.paused()) resume();
        else s_.pause();
      } else if (k == SDLK_RIGHT && paused_)
        select_pass(std::min(pass_ + 1, static_cast<int>(paused_->passes.size()) - 1));
      else if (k == SDLK_LEFT && paused_) select_pass(std::max(pass_ - 1, 0));
      else if (k == SDLK_ESCAPE && !scripted_) {
        SDL_Event q;
        q.type = SDL_QUIT;
        SDL_PushEvent(&q);
      }
      if ((f != 0 || r != 0 || u != 0) && !s_.paused()) {
        nav.walk(f, r, u);
        s_.camera_moved();
        changed();
      }
      break;
    }
    default: break;
  }
}

void App::select_pass(int ordinal) {
  if (!paused_ || ordinal < 0 || ordinal >= static_cast<int>(paused_->passes.size())) return;
  pass_ = ordinal;
  requested_pass_ = ordinal;
  s_.request_pass(ordinal);
}

const Picture* App::shown_picture() const {
  if (!pictures_) return nullptr;
  const int z = static_cast<int>(shown_) - static_cast<int>(Shown::Depth0);
  if (shown_ == Shown::Color) return &pictures_->color;
  if (shown_ == Shown::Stencil) return pictures_->stencil ? &*pictures_->stencil : nullptr;
  if (shown_ == Shown::Accum) return pictures_->accum ? &*pictures_->accum : nullptr;
  for (const auto& [i, p] : pictures_->depth)
    if (i == z) return &p;
  return nullptr;
}

void App::show_pass_buffer() {
  if (!pictures_) return;
  const Picture* pic = shown_picture();
  upload(pic ? *pic : pictures_->color);  // a buffer the frame does not have: its colour
}

void App::resume() {
  s_.resume();
  paused_.reset();
  pictures_.reset();
  pass_ = -1;
}

void App::take_results() {
  if (std::optional<FrameResult> r = s_.take_frame()) {
    if (r->job == s_.current_job() && !s_.paused()) {
      if (!r->error.empty()) {
        frame_error_ = r->error;
      } else {
        frame_error_.clear();
        upload(r->picture);
        ++frames_shown_;
        if (r->job != timed_job_) {  // the first picture of a job: one sample drawn
          timed_job_ = r->job;
          frame_ms_.push_back(r->figures.ms);
          frame_exposures_.push_back(r->figures.exposure);
          if (latency_pending_) latency_ms_ = now_ms() - change_at_, latency_pending_ = false;
        }
        if (r->complete) figures_ = r->figures;
      }
      frame_ = std::move(r);
    }
  }
  if (std::optional<PausedFrame> p = s_.take_paused()) {
    if (!p->error.empty()) {
      frame_error_ = p->error;
    } else {
      paused_ = std::move(p);
      figures_ = paused_->figures;
      select_pass(static_cast<int>(paused_->passes.size()) - 1);
    }
  }
  if (std::optional<PassPictures> p = s_.take_pass()) {
    if (p->ordinal == requested_pass_) {
      pictures_ = std::move(p);
      requested_pass_ = -1;
      show_pass_buffer();
    }
  }
  if (std::optional<std::vector<PixelValues>> v = s_.take_pixel()) {
    pixel_ = std::move(*v);
    pixel_requested_ = false;
  }
  const std::string err = s_.take_error();
  if (!err.empty()) frame_error_ = err;
}

// ---- the script ----

bool App::step_script() {
  if (waiting_) {
    const bool done = s_.paused() ? paused_ && requested_pass_ < 0 && !pixel_requested_ && !s_.busy()
                                  : frame_ && frame_->job == s_.current_job() &&
                                        (frame_->complete || !frame_->error.empty()) && !s_.busy();
    if (!frame_error_.empty()) script_error(*waiting_on_, "the frame failed: " + frame_error_);
    if (!done) return true;
    waiting_ = false;
  }
  if (next_ >= script_.size()) return !scripted_;  // a script without quit ends the session
  const Action& a = script_[next_++];
  if (a.verb == "quit") return false;
  run_action(a);
  return true;
}

void App::run_action(const Action& a) {
  Navigator& nav = s_.navigator();
  auto wait = [&] {
    waiting_ = true;
    waiting_on_ = &a;
  };
  if (a.verb == "set") {
    changed();  // before: a setting changed meters the exposure, part of the change's latency
    const std::string err = s_.set(a.args[0], a.args[1]);
    if (!err.empty()) script_error(a, err);
  } else if (a.verb == "hw") {
    const std::string err = s_.set_hw(a.args[0], a.args[1]);
    if (!err.empty()) script_error(a, err);
    changed();
  } else if (a.verb == "camera") {
    changed();
    const std::string err = s_.select_camera(static_cast<int>(a.numbers[0]));
    if (!err.empty()) script_error(a, err);
  } else if (a.verb == "key") {
    const int n = a.numbers.empty() ? 1 : static_cast<int>(a.numbers[0]);
    static const std::map<std::string, SDL_Keycode> keys = {
        {"w", SDLK_w}, {"a", SDLK_a}, {"s", SDLK_s}, {"d", SDLK_d},       {"q", SDLK_q},        {"e", SDLK_e},
        {"c", SDLK_c}, {"p", SDLK_p}, {"m", SDLK_m}, {"left", SDLK_LEFT}, {"right", SDLK_RIGHT}};
    for (int i = 0; i < n; ++i) {
      SDL_Event e{};
      e.type = SDL_KEYDOWN;
      e.key.keysym.sym = keys.at(a.args[0]);
      handle_event(e);
    }
  } else if (a.verb == "drag") {
    const int button = a.args[0] == "left"    ? SDL_BUTTON_LEFT
                       : a.args[0] == "right" ? SDL_BUTTON_RIGHT
                                              : SDL_BUTTON_MIDDLE;
    const double x0 = a.numbers[0], y0 = a.numbers[1], x1 = a.numbers[2], y1 = a.numbers[3];
    if (!in_image(static_cast<int>(x0), static_cast<int>(y0)))
      script_error(a, "the drag starts outside the " + std::to_string(s_.width()) + "x" + std::to_string(s_.height()) +
                          " image");
    const int steps = a.numbers.size() > 4 ? static_cast<int>(a.numbers[4]) : 8;
    SDL_Event e{};
    e.type = SDL_MOUSEBUTTONDOWN;
    e.button.button = static_cast<uint8_t>(button);
    e.button.x = static_cast<int>(x0), e.button.y = static_cast<int>(y0);
    // Straight to the viewer's handler: ImGui does not see a scripted drag (nothing to capture it).
    drag_button_ = button, drag_x_ = press_x_ = e.button.x, drag_y_ = press_y_ = e.button.y, dragged_ = false;
    for (int i = 1; i <= steps; ++i) {
      SDL_Event m{};
      m.type = SDL_MOUSEMOTION;
      m.motion.x = static_cast<int>(std::lround(x0 + (x1 - x0) * i / steps));
      m.motion.y = static_cast<int>(std::lround(y0 + (y1 - y0) * i / steps));
      handle_event(m);
    }
    drag_button_ = 0;
  } else if (a.verb == "scroll") {
    if (s_.paused()) script_error(a, "scroll while paused (resume first)");
    nav.zoom(a.numbers[0]);
    s_.camera_moved();
    changed();
  } else if (a.verb == "wait") {
    wait();
  } else if (a.verb == "pause") {
    if (!s_.paused()) s_.pause();
    wait();
  } else if (a.verb == "resume") {
    if (s_.paused()) resume();
    changed();
  } else if (a.verb == "pass") {
    if (!s_.paused()) {
      s_.pause();
      // The pass is chosen once the list is there: run this action again after waiting.
      --next_;
      wait();
      return;
    }
    if (!paused_) {
      --next_;
      wait();
      return;
    }
    const int n = static_cast<int>(a.numbers[0]);
    if (n >= static_cast<int>(paused_->passes.size()))
      script_error(a, "pass " + std::to_string(n) + ": the frame has " + std::to_string(paused_->passes.size()) +
                          " passes (0.." + std::to_string(paused_->passes.size() - 1) + ")");
    select_pass(n);
    wait();
  } else if (a.verb == "buffer") {
    shown_ = shown_of(a.args[0]);
    if (s_.paused()) show_pass_buffer();
    if (pictures_ && !shown_picture()) script_error(a, "the frame has no " + a.args[0] + " buffer");
  } else if (a.verb == "pixel") {
    if (!s_.paused()) script_error(a, "pixel: pause first (the inspector reads a paused frame)");
    const int x = static_cast<int>(a.numbers[0]), y = static_cast<int>(a.numbers[1]);
    if (!in_image(x, y)) script_error(a, "the pixel is outside the image");
    pixel_x_ = x, pixel_y_ = y;
    s_.request_pixel(x, s_.height() - 1 - y);
    pixel_requested_ = true;
    wait();
  } else if (a.verb == "screenshot") {
    screenshot_path_ = a.args[0];
    screenshot_whole_ = false;
  } else if (a.verb == "window") {
    screenshot_path_ = a.args[0];
    screenshot_whole_ = true;
  } else if (a.verb == "command") {
    std::string text;
    for (const std::string& arg : s_.command_line()) text += arg + "\n";
    OutputFiles out;
    out.declare(a.args[0], "command");
    out.write(a.args[0], text);
    out.commit();
  } else if (a.verb == "stats") {
    nlohmann::json j;
    j["scene"] = s_.options().scene;
    j["width"] = s_.width();
    j["height"] = s_.height();
    j["frames_timed"] = frame_ms_.size();
    j["frame_ms"] = frame_ms_;
    j["median_frame_ms"] = median(frame_ms_);
    j["fps"] = frame_ms_.empty() ? 0.0 : 1000.0 / median(frame_ms_);
    j["change_latency_ms"] = latency_ms_;
    j["pictures_shown"] = frames_shown_;
    j["passes"] = figures_.passes;
    j["exposure"] = s_.exposure();
    j["exposure_auto"] = s_.exposure_auto();
    j["frame_exposures"] = frame_exposures_;
    j["meter_ms"] = s_.meter().ms;  // the last meter's time (0 with a fixed exposure)
    OutputFiles out;
    out.declare(a.args[0], "stats");
    write_json_file(out, a.args[0], j);
    out.commit();
  }
}

// ---- the panels ----

void App::draw_frame_tab() {
  const Figures& f = figures_;
  if (!frame_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", frame_error_.c_str());
  if (frame_) {
    const float done =
        static_cast<float>(frame_->samples_done) / static_cast<float>(std::max(frame_->samples_total, 1));
    char label[64];
    std::snprintf(label, sizeof label, "%d / %d samples%s", frame_->samples_done, frame_->samples_total,
                  frame_->complete ? " (converged)" : "");
    ImGui::ProgressBar(s_.paused() ? 1.0f : done, ImVec2(-1, 0), label);
  }
  ImGui::Text("one sample: %.1f ms, all: %.1f ms", f.ms, f.total_ms);
  ImGui::Text("passes: %d (every sample's)", f.passes);
  if (ImGui::TreeNode("passes by kind")) {
    for (int k = 0; k < kPassKindCount; ++k)
      if (f.passes_by_kind[k] > 0) ImGui::BulletText("%s: %d", kPassKindNames[k].name.data(), f.passes_by_kind[k]);
    ImGui::TreePop();
  }
  if (f.specular)
    ImGui::Text("specular images: %lld drawn, %lld predicted", static_cast<long long>(f.specular_images),
                static_cast<long long>(f.specular_predicted));
  if (f.shadows)
    ImGui::TextWrapped("shadow generations: %lld (predicted %lld); SHAD_ZERO %d, SHAD_MIN %d",
                       static_cast<long long>(f.shadow_generations),
                       static_cast<long long>(f.shadow_generations_predicted), f.shad_zero, f.shad_min);
  if (f.transparent)
    ImGui::Text("transparency: %d iterations, %d layers", f.transparency_iterations, f.transparency_layers);
  ImGui::Text("memory: %.1f bytes per pixel", f.bytes_per_pixel);
  ImGui::Text("fragments: %llu", static_cast<unsigned long long>(f.fragments));
  draw_exposure();
  if (frame_ && frame_->complete) ImGui::Text("colour hash: %s", frame_->color_hash.c_str());
  if (latency_ms_ >= 0) ImGui::Text("last change to picture: %.0f ms", latency_ms_);
  ImGui::Separator();
  ImGui::TextWrapped("camera: %s", f.camera.c_str());
  const int cameras = static_cast<int>(s_.scene().cameras.size());
  for (int i = 0; i < cameras; ++i) {
    const std::string name = std::to_string(i) + ": " + s_.scene().cameras[static_cast<size_t>(i)].name;
    if (ImGui::Button(name.c_str())) {
      hw_error_ = s_.select_camera(i);
      changed();
    }
    if (i + 1 < cameras) ImGui::SameLine();
  }
  {
    // Decluttering (chapter 8) and sorted transparency (section 3.3) at hand: the method of the
    // blended meshes and of a transparency surface.
    const Setting* method = find_setting("transparency.method");
    const std::string cur = method->get(s_.settings());
    if (ImGui::BeginCombo("transparency.method", cur.c_str())) {
      for (const std::string& w : split_bar(method->values))
        if (ImGui::Selectable(w.c_str(), w == cur)) hw_error_ = s_.set("transparency.method", w), changed();
      ImGui::EndCombo();
    }
  }
  if (s_.has_clip_surface()) {
    ImGui::Checkbox("drag the clipping surface (C)", &clip_drag_);
    const std::string mode = s_.value_of("clip.mode").empty() ? "clip" : s_.value_of("clip.mode");
    if (ImGui::RadioButton("clip", mode == "clip")) s_.set("clip.mode", "clip"), changed();
    ImGui::SameLine();
    if (ImGui::RadioButton("transparent", mode == "transparent")) s_.set("clip.mode", "transparent"), changed();
  }
  if (!hw_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", hw_error_.c_str());
  ImGui::Separator();
  std::string cmd = "onyx render";
  for (const std::string& a : s_.command_line()) cmd += " " + a;
  ImGui::TextWrapped("as: %s", cmd.c_str());
  if (ImGui::Button("copy the command")) SDL_SetClipboardText(cmd.c_str());
  ImGui::TextDisabled("left drag orbit, right drag look, middle drag pan, wheel zoom");
  ImGui::TextDisabled("WASD/QE walk, C clip surface, P pause (pass browser), H overlay");
  ImGui::TextDisabled("M meter the exposure again");
}

// The exposure every frame is drawn at: metered once (auto) and kept while the view moves, or
// fixed by lighting.exposure.
void App::draw_exposure() {
  if (!s_.exposure_auto()) {
    ImGui::Text("exposure: %.4g (fixed: lighting.exposure)", static_cast<double>(s_.exposure()));
    return;
  }
  const ExposureMeter& m = s_.meter();
  ImGui::Text("exposure: %.4g (auto: metered %s)", static_cast<double>(s_.exposure()),
              s_.moved_since_meter() ? "from an earlier view" : "from this view");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "metered once from a %dx%d preview (%zu of %zu covered pixels lit, %.1f ms) when the session\n"
        "started or a setting changed; kept while the camera moves (lighting.exposure=VALUE fixes it)",
        m.width, m.height, m.lit, m.covered, m.ms);
  ImGui::SameLine();
  if (ImGui::SmallButton("meter again (M)")) changed(), s_.meter_again();
}

void App::draw_settings_tab() {
  const RenderSettings& cur = s_.settings();
  for (const SettingGroup& g : settings_table()) {
    bool any = false;
    for (const Setting& st : g.settings) any = any || (st.readers & kReadByScenes);
    if (!any || !ImGui::CollapsingHeader(g.title.c_str())) continue;
    for (const Setting& st : g.settings) {
      if (!(st.readers & kReadByScenes)) continue;
      ImGui::PushID(st.key.c_str());
      const std::string value = st.get(cur);
      const bool set_here = !s_.value_of(st.key).empty();
      std::string err;
      if (st.type == SettingType::Bool || st.type == SettingType::Choice) {
        const std::vector<std::string> words = split_bar(st.values);
        if (ImGui::BeginCombo(st.key.c_str(), value.c_str())) {
          for (const std::string& w : words)
            if (ImGui::Selectable(w.c_str(), w == value)) err = s_.set(st.key, w), changed();
          ImGui::EndCombo();
        }
      } else {
        std::string& edit = edits_.try_emplace(st.key, value).first->second;
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s", edit.c_str());
        if (ImGui::InputText(st.key.c_str(), buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) {
          edit = buf;
          err = s_.set(st.key, edit);
          changed();
          if (err.empty()) edits_.erase(st.key);
        } else {
          edit = buf;
          if (!ImGui::IsItemActive() && edit_errors_.find(st.key) == edit_errors_.end()) edit = value;
        }
      }
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s\n(%s; default %s)", st.help.c_str(), st.values.c_str(), st.default_value.c_str());
      if (!err.empty()) edit_errors_[st.key] = err;
      else if (ImGui::IsItemDeactivatedAfterEdit() || set_here) edit_errors_.erase(st.key);
      if (set_here) {
        ImGui::SameLine();
        if (ImGui::SmallButton("reset")) s_.set(st.key, ""), edits_.erase(st.key), changed();
      }
      auto e = edit_errors_.find(st.key);
      if (e != edit_errors_.end()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", e->second.c_str());
      ImGui::PopID();
    }
  }
}

void App::draw_hardware_tab() {
  ImGui::TextWrapped("The configuration is fitted to what the frame needs; a key given here is pinned (--hw).");
  const nlohmann::json hw = hardware_json(s_.hardware());
  for (const std::string& key : HardwareConfig::keys()) {
    if (key == "width" || key == "height") continue;
    ImGui::PushID(key.c_str());
    std::string shown = hw.contains(key) ? (hw[key].is_string() ? hw[key].get<std::string>() : hw[key].dump()) : "";
    std::string pinned;
    for (const auto& [k, v] : s_.hw_sets())
      if (k == key) pinned = v;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s", pinned.empty() ? shown.c_str() : pinned.c_str());
    if (ImGui::InputText(key.c_str(), buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) {
      hw_error_ = s_.set_hw(key, buf);
      changed();
    }
    if (!pinned.empty()) {
      ImGui::SameLine();
      if (ImGui::SmallButton("unpin")) hw_error_ = s_.set_hw(key, ""), changed();
    }
    ImGui::PopID();
  }
  if (!hw_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", hw_error_.c_str());
  ImGui::Text("framebuffer: %s (%.1f bytes per pixel)", format_bytes(framebuffer_memory(s_.hardware()).bytes).c_str(),
              static_cast<double>(framebuffer_memory(s_.hardware()).bytes) / (s_.width() * s_.height()));
}

void App::draw_passes_tab() {
  if (!s_.paused()) {
    if (ImGui::Button("pause on this frame (P)")) s_.pause();
    ImGui::TextWrapped("Pausing records the frame and lists its passes as --dump-passes numbers them.");
    return;
  }
  if (ImGui::Button("resume (P)")) {
    resume();
    return;
  }
  if (!paused_) {
    ImGui::Text("recording the frame...");
    return;
  }
  const int n = static_cast<int>(paused_->passes.size());
  ImGui::SameLine();
  if (ImGui::ArrowButton("prev", ImGuiDir_Left)) select_pass(std::max(pass_ - 1, 0));
  ImGui::SameLine();
  if (ImGui::ArrowButton("next", ImGuiDir_Right)) select_pass(std::min(pass_ + 1, n - 1));
  ImGui::SameLine();
  ImGui::Text("pass %d of %d%s", pass_, n, requested_pass_ >= 0 ? " (replaying)" : "");
  for (int i = 0; i < 7; ++i) {
    const int z = i - static_cast<int>(Shown::Depth0);
    if (z >= 0 && z < 4 && z >= s_.hardware().depth_buffers) continue;
    if (i > 0) ImGui::SameLine();
    if (ImGui::RadioButton(kShownNames[i], shown_ == static_cast<Shown>(i))) {
      shown_ = static_cast<Shown>(i);
      show_pass_buffer();
    }
  }
  if (shown_ == Shown::Stencil) {
    // The palette of the stencil pictures, the shadow volumes' levels marked (chapter 4: counted
    // around SHAD_ZERO, the specular recursion kept below SHAD_MIN).
    auto swatch = [](int v) {
      uint8_t c[3];
      stencil_colour(static_cast<uint16_t>(v), c);
      ImGui::ColorButton("##s", ImVec4(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1), ImGuiColorEditFlags_NoTooltip,
                         ImVec2(14, 14));
    };
    const int lo = figures_.shadows ? std::max(figures_.shad_zero - 3, 0) : 0;
    for (int v = lo; v <= lo + 8; ++v) {
      ImGui::PushID(v);
      swatch(v);
      ImGui::PopID();
      ImGui::SameLine(0, 2);
      ImGui::Text("%d%s", v, figures_.shadows && v == figures_.shad_zero ? " ZERO" : "");
      if (v < lo + 8) ImGui::SameLine();
    }
    if (figures_.shadows) {
      ImGui::PushID("min");
      swatch(figures_.shad_min);
      ImGui::PopID();
      ImGui::SameLine();
      ImGui::Text("SHAD_MIN = %d (specular recursion below it), SHAD_ZERO = %d", figures_.shad_min, figures_.shad_zero);
    }
  }
  ImGui::BeginChild("passes", ImVec2(0, 260), true);
  ImGuiListClipper clip;
  clip.Begin(n);
  while (clip.Step())
    for (int i = clip.DisplayStart; i < clip.DisplayEnd; ++i) {
      const PassEntry& p = paused_->passes[static_cast<size_t>(i)];
      char line[256];
      std::snprintf(line, sizeof line, "%03d %*s%s %s", i, 2 * p.depth, "", to_string(p.kind).data(), p.label.c_str());
      if (ImGui::Selectable(line, i == pass_)) select_pass(i);
    }
  ImGui::EndChild();
  if (pass_ >= 0 && pass_ < n) {
    const PassEntry& p = paused_->passes[static_cast<size_t>(pass_)];
    ImGui::Text("%s: %s (%llu commands)", to_string(p.kind).data(), p.label.c_str(),
                static_cast<unsigned long long>(p.commands));
    if (ImGui::TreeNode("unit counters")) {
      const nlohmann::json c = counters_json(p.counters);
      for (const auto& [unit, fields] : c.items())
        for (const auto& [name, v] : fields.items())
          if (v.is_number() && v.get<double>() != 0)
            ImGui::BulletText("%s.%s: %s", unit.c_str(), name.c_str(), v.dump().c_str());
      ImGui::TreePop();
    }
  }
  ImGui::Separator();
  if (pixel_x_ < 0) {
    ImGui::TextWrapped("Click the image to inspect a pixel after every pass.");
    return;
  }
  ImGui::Text("pixel (%d, %d) from the top left%s", pixel_x_, pixel_y_, pixel_requested_ ? " (replaying)" : "");
  if (pixel_.empty()) return;
  if (ImGui::BeginTable("pixel", 5, ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders,
                        ImVec2(0, 220))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("pass");
    ImGui::TableSetupColumn("colour 0");
    ImGui::TableSetupColumn("Z buffers");
    ImGui::TableSetupColumn("stencil");
    ImGui::TableSetupColumn("accum");
    ImGui::TableHeadersRow();
    ImGuiListClipper rows;
    rows.Begin(static_cast<int>(pixel_.size()));
    while (rows.Step())
      for (int i = rows.DisplayStart; i < rows.DisplayEnd; ++i) {
        const PixelValues& v = pixel_[static_cast<size_t>(i)];
        ImGui::TableNextRow();
        if (i == pass_) ImGui::TableSetBgColor(ImGuiTableBgTarget_RowBg0, IM_COL32(80, 80, 20, 255));
        ImGui::TableNextColumn();
        ImGui::Text("%03d", i);
        ImGui::TableNextColumn();
        ImGui::Text("%.3f %.3f %.3f", v.color[0][0], v.color[0][1], v.color[0][2]);
        ImGui::TableNextColumn();
        std::string z;
        for (int b = 0; b < PixelValues::kMaxBuffers; ++b)
          if (v.has_depth[b]) {
            char t[32];
            std::snprintf(t, sizeof t, "%s%.6f", z.empty() ? "" : " ", v.depth[b]);
            z += t;
          }
        ImGui::TextUnformatted(z.c_str());
        ImGui::TableNextColumn();
        if (v.has_stencil && figures_.shadows && v.stencil != 0)
          ImGui::Text("%u (Z%+d)", static_cast<unsigned>(v.stencil), static_cast<int>(v.stencil) - figures_.shad_zero);
        else if (v.has_stencil) ImGui::Text("%u", static_cast<unsigned>(v.stencil));
        ImGui::TableNextColumn();
        if (v.has_accum) ImGui::Text("%.3f %.3f %.3f", v.accum[0], v.accum[1], v.accum[2]);
      }
    ImGui::EndTable();
  }
}

void App::draw_ui() {
  ImGui_ImplOpenGL2_NewFrame();
  ImGui_ImplSDL2_NewFrame();
  ImGui::NewFrame();
  ImDrawList* bg = ImGui::GetBackgroundDrawList();
  // The image area: the texture 1:1 at the window's top left, rows flipped (the buffer's row 0 is
  // the bottom).
  bg->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture_)), ImVec2(0, 0),
               ImVec2(static_cast<float>(s_.width()), static_cast<float>(s_.height())), ImVec2(0, 1), ImVec2(1, 0));
  const bool clean = !screenshot_path_.empty() && !screenshot_whole_;  // a screenshot shows the image alone
  if (overlay_ && !clean && frame_) {
    char hud[160];
    std::snprintf(hud, sizeof hud, "%s%.1f ms  %d passes  %d/%d samples", s_.paused() ? "paused  " : "",
                  figures_.ms > 0 ? figures_.ms : frame_->figures.ms, figures_.passes, frame_->samples_done,
                  frame_->samples_total);
    bg->AddRectFilled(ImVec2(4, 4), ImVec2(8 + ImGui::CalcTextSize(hud).x, 8 + ImGui::GetTextLineHeight()),
                      IM_COL32(0, 0, 0, 160));
    bg->AddText(ImVec2(6, 6), IM_COL32(255, 255, 255, 255), hud);
    if (pixel_x_ >= 0 && s_.paused())
      bg->AddRect(ImVec2(static_cast<float>(pixel_x_) - 3.f, static_cast<float>(pixel_y_) - 3.f),
                  ImVec2(static_cast<float>(pixel_x_) + 4.f, static_cast<float>(pixel_y_) + 4.f),
                  IM_COL32(255, 255, 0, 255));
  }
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(s_.width()), 0));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(kPanelWidth), static_cast<float>(window_h_)));
  ImGui::Begin("onyx view", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  if (ImGui::BeginTabBar("tabs")) {
    if (ImGui::BeginTabItem("Frame")) draw_frame_tab(), ImGui::EndTabItem();
    if (ImGui::BeginTabItem("Settings")) draw_settings_tab(), ImGui::EndTabItem();
    if (ImGui::BeginTabItem("Hardware")) draw_hardware_tab(), ImGui::EndTabItem();
    // Pausing (P, the script's pause or pass) brings the pass browser forward once.
    const bool bring = s_.paused() && !passes_shown_;
    passes_shown_ = s_.paused();
    if (ImGui::BeginTabItem("Passes", nullptr, bring ? ImGuiTabItemFlags_SetSelected : 0))
      draw_passes_tab(), ImGui::EndTabItem();
    ImGui::EndTabBar();
  }
  ImGui::End();
  ImGui::Render();
  glViewport(0, 0, window_w_, window_h_);
  glClearColor(0.1f, 0.1f, 0.12f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL2_RenderDrawData(ImGui::GetDrawData());
}

int App::run() {
  open_window();
  s_.restart();
  changed();
  bool running = true;
  while (running) {
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      ImGui_ImplSDL2_ProcessEvent(&e);
      if (e.type == SDL_QUIT) running = false;
      else if (!scripted_) handle_event(e);
    }
    take_results();
    if (running && scripted_) running = step_script();
    draw_ui();
    if (!screenshot_path_.empty()) {
      screenshot(screenshot_path_, screenshot_whole_);
      screenshot_path_.clear();
    }
    SDL_GL_SwapWindow(window_);
    if (scripted_ && !waiting_) continue;
    SDL_Delay(scripted_ ? 2 : (s_.busy() ? 8 : 15));
  }
  close_window();
  return 0;
}

}  // namespace

int run_app(Session& session, std::vector<Action> script, bool scripted) {
  App app(session, std::move(script), scripted);
  return app.run();
}

}  // namespace onyx::view
