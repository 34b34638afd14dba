#include "tools/view/session.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "io/stats_json.hpp"
#include "scenes/bundled.hpp"
#include "scenes/conventions.hpp"
#include "scenes/gltf_loader.hpp"
#include "techniques/frame/frame_figures.hpp"
#include "tools/view/pass_order.hpp"

namespace onyx::view {
namespace {

// Thrown on the worker when a newer job replaced the running one (not an onyx::Error: nothing
// below catches it), and when a replay has reached the pass it was run for.
struct Cancelled {};
struct ReachedPass {};

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The accumulation buffer holding done - 1 frames at 1 / n each and the colour buffer frame
// done: the average of the done frames, as a picture (the colour buffer's conversion).
Picture running_average(const AccumImage& acc, const ColorImage& c, int done, int n) {
  Picture pic{acc.width, acc.height, std::vector<uint8_t>(static_cast<size_t>(acc.width) * acc.height * 3)};
  const size_t px = static_cast<size_t>(acc.width) * acc.height;
  const float scale = static_cast<float>(n) / static_cast<float>(done);
  const float inv_n = 1.0f / static_cast<float>(n);
  for (size_t i = 0; i < px; ++i)
    for (int k = 0; k < 3; ++k) {
      const float cv =
          c.format == ColorFormat::RGBA8 ? static_cast<float>(c.rgba8[i * 4 + k]) / 255.0f : c.rgba32f[i * 4 + k];
      pic.rgb[i * 3 + k] = unorm8((acc.values[i * 4 + k] + cv * inv_n) * scale);
    }
  return pic;
}

Figures figures_of(const SceneRenderResult& sr, Context& ctx, bool settings_exposure_auto) {
  Figures f;
  const FrameStats st = ctx.stats();
  f.passes = st.pass_count();
  for (int k = 0; k < kPassKindCount; ++k) f.passes_by_kind[k] = st.pass_count(static_cast<PassKind>(k));
  f.fragments = st.total.raster_fragments;
  f.specular = sr.specular_active;
  f.specular_images = sr.specular.images;
  f.specular_predicted = specular_images_predicted(sr.specular);
  f.shadows = sr.shadows_active;
  f.shadow_generations = sr.shadows.generations;
  f.shadow_generations_predicted = shadow_generations_predicted(sr);  // section 7.2's L (1 + I), as --stats
  f.shad_zero = static_cast<int>(sr.shadows.shad_zero);
  f.shad_min = static_cast<int>(sr.shadows.shad_min);
  f.transparent = sr.transparent_meshes > 0;
  f.transparency_iterations = sr.transparency.iterations;
  f.transparency_layers = sr.transparency.layers;
  const HardwareConfig& hw = ctx.config();
  f.bytes_per_pixel = bytes_per_pixel(hw);
  f.exposure = sr.prepared.exposure;
  f.exposure_auto = settings_exposure_auto;
  f.camera = sr.prepared.camera;
  return f;
}

// The keys the navigation writes as the view moves: they do not meter the exposure again.
bool navigation_key(const std::string& key) {
  return key == "camera.position" || key == "camera.target" || key == "clip.offset";
}

// The image size (camera_image_size) and the line that says where it comes from.
ImageSize view_image_size(const Scene& scene, const ViewOptions& o, int camera_index, std::string& line) {
  ImageSize size = camera_image_size(scene, camera_index, o.width, o.height, o.width_given, o.height_given);
  const size_t k = static_cast<size_t>(std::max(camera_index, 0));
  const bool has_aspect = k < scene.cameras.size() && scene.cameras[k].perspective && scene.cameras[k].aspect > 0.0f;
  const std::string wxh = std::to_string(size.width) + "x" + std::to_string(size.height);
  char ratio[32] = "";
  if (has_aspect) std::snprintf(ratio, sizeof ratio, "%.4g", static_cast<double>(scene.cameras[k].aspect));
  if (!size.note.empty()) line = "note: " + size.note;
  else if (has_aspect && !(o.width_given && o.height_given))
    line = "the image is " + wxh + ", the aspectRatio " + ratio + " of camera '" + scene.cameras[k].name +
           "' (--width or --height sets the size)";
  else line = "the image is " + wxh + (o.width_given || o.height_given ? " (--width/--height)" : " (the default)");
  return size;
}

}  // namespace

Session::Session(const ViewOptions& options) : options_(options) {
  GltfLimits limits;
  if (options.max_bytes > 0) limits.max_bytes = options.max_bytes;
  scene_ = load_gltf(resolve_scene(options.scene), limits);
  sets_ = options.sets;
  const bool aa_given =
      std::any_of(sets_.begin(), sets_.end(), [](const auto& kv) { return kv.first == "aa.samples"; });
  if (!aa_given && options.samples > 1) sets_.emplace_back("aa.samples", std::to_string(options.samples));
  hw_sets_ = options.hw_sets;
  {
    RenderSettings s;
    for (const auto& [k, v] : sets_) apply_setting(s, k, v);
    const ImageSize size = view_image_size(scene_, options, s.camera_index, size_line_);
    width_ = size.width;
    height_ = size.height;
  }
  apply();  // the keys were checked by the caller's parse
  if (!hw_error_.empty()) throw Error(hw_error_);
  glm::vec3 lo, hi;
  scene_bounds(scene_, lo, hi);
  const bool bounded = lo.x <= hi.x;
  start_at_camera(bounded ? 0.5 * (glm::dvec3(lo) + glm::dvec3(hi)) : std::optional<glm::dvec3>(),
                  bounded ? 0.5 * glm::length(glm::dvec3(hi) - glm::dvec3(lo)) : 1.0);
  worker_ = std::thread([this] { worker_loop(); });
}

Session::~Session() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    ++job_;  // the running job stops at its next check
  }
  wake_.notify_all();
  worker_.join();
}

// ---- settings ----

namespace {

// Sets key to value in place (or appends it); an empty value removes the key.
void assign(KeyValues& kv, const std::string& key, const std::string& value) {
  auto it = std::find_if(kv.begin(), kv.end(), [&](const auto& e) { return e.first == key; });
  if (value.empty()) {
    if (it != kv.end()) kv.erase(it);
  } else if (it != kv.end()) {
    it->second = value;
  } else {
    kv.emplace_back(key, value);
  }
}

}  // namespace

std::string Session::value_of(const std::string& key) const {
  for (const auto& [k, v] : sets_)
    if (k == key) return v;
  return {};
}

void Session::apply(bool meter) {
  RenderSettings s;
  for (const auto& [k, v] : sets_) apply_setting(s, k, v);
  settings_ = s;
  std::string keys;
  for (const auto& [k, v] : sets_)
    if (!navigation_key(k)) keys += k + "=" + v + "\n";
  HardwareConfig base;
  base.width = width();
  base.height = height();
  std::vector<std::string> pinned;
  hw_error_.clear();
  try {
    if (settings_.exposure >= 0.0f) {
      exposure_ = settings_.exposure;
      meter_ = ExposureMeter{};
      metered_ = moved_since_meter_ = false;
    } else if (meter || !metered_ || keys != metered_keys_) {
      // Metered from the current view; kept (pinned) until a setting changes or meter_again.
      metered_ = false;
      meter_ = ExposureMeter{};
      exposure_ = scene_exposure(scene_, settings_, width(), height(), &meter_);
      metered_keys_ = keys;
      metered_ = true;
      moved_since_meter_ = false;
    }
    for (const auto& [k, v] : hw_sets_) {
      base.set(k, v);
      pinned.push_back(k);
    }
    const std::vector<TechniqueRequirement> reqs = frame_requirements(scene_, settings_, width(), height());
    hw_ = fit_hardware(base, reqs, pinned);
    hw_.validate();
    // A pinned key below a technique's need: said here, as Context::require will say it.
    for (const TechniqueRequirement& t : reqs) check_requirements(hw_, t.req, t.technique);
  } catch (const Error& e) {
    hw_error_ = e.what();
  }
}

std::string Session::set(const std::string& key, const std::string& value) {
  const Setting* s = find_setting(key);
  if (!s) return "unknown key '" + key + "' (onyx settings lists them)";
  if (!(s->readers & kReadByScenes)) return setting_not_read(key, kReadByScenes);
  KeyValues next = sets_;
  assign(next, key, value);
  try {
    RenderSettings trial;
    for (const auto& [k, v] : next) apply_setting(trial, k, v);
    // What the frame checks before it draws (a camera index past the last, an unknown mesh).
    frame_requirements(scene_, trial, width(), height());
  } catch (const Error& e) {
    return e.what();
  }
  sets_ = std::move(next);
  apply();
  restart();
  return hw_error_;
}

std::string Session::set_hw(const std::string& key, const std::string& value) {
  if (key == "width" || key == "height") return "the image size is the window's (onyx view --width/--height)";
  if (!value.empty()) {
    try {
      HardwareConfig trial;
      trial.set(key, value);
    } catch (const Error& e) {
      return e.what();
    }
  }
  KeyValues next = hw_sets_;
  assign(next, key, value);
  const KeyValues before = hw_sets_;
  hw_sets_ = std::move(next);
  apply();
  if (!hw_error_.empty()) {
    const std::string err = hw_error_;
    hw_sets_ = before;
    apply();
    return err;
  }
  restart();
  return {};
}

RenderSettings Session::frame_settings() const {
  RenderSettings s = settings_;
  s.exposure = exposure_;
  return s;
}

namespace {

// A float as text that the settings' parser (strtod, then to float) reads back as the same float:
// the shortest that does, or 9 significant digits, which always do.
std::string float_text(float v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  std::string text(buf, r.ptr);
  if (static_cast<float>(std::strtod(text.c_str(), nullptr)) == v) return text;
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

}  // namespace

std::vector<std::string> Session::command_line() const {
  std::vector<std::string> args{options_.scene, "--width", std::to_string(width()), "--height",
                                std::to_string(height())};
  for (const auto& [k, v] : sets_) {
    if (k == "lighting.exposure") continue;  // below, as the frames use it
    args.push_back("--set");
    args.push_back(k + "=" + v);
  }
  // The exposure the frames are drawn at: the metered value when auto (onyx render would meter
  // a moved camera's view again).
  args.push_back("--set");
  args.push_back("lighting.exposure=" + (exposure_auto() ? float_text(exposure_) : value_of("lighting.exposure")));
  for (const auto& [k, v] : hw_sets_) {
    args.push_back("--hw");
    args.push_back(k + "=" + v);
  }
  return args;
}

// ---- the camera ----

double Session::fov_degrees() const {
  if (settings_.camera_fov >= 0.0) return settings_.camera_fov;
  const SceneCamera cam = view_camera(scene_, settings_, width(), height());
  return cam.perspective ? static_cast<double>(cam.yfov) * 180.0 / 3.14159265358979323846 : 45.0;
}

void Session::camera_moved() {
  assign(sets_, "camera.position", point_text(nav_.eye()));
  assign(sets_, "camera.target", point_text(nav_.target()));
  apply();
  moved_since_meter_ = metered_;
  restart();
}

bool Session::meter_again() {
  if (!exposure_auto()) return false;
  const float before = exposure_;
  apply(true);
  restart();
  return exposure_ != before;
}

std::string Session::select_camera(int index) {
  const KeyValues before = sets_;
  assign(sets_, "camera.position", "");
  assign(sets_, "camera.target", "");
  const std::string err = set("camera.index", std::to_string(index));
  if (!err.empty()) {
    sets_ = before;
    apply();
    return err;
  }
  start_at_camera(nav_.target(), nav_.scale());
  return {};
}

void Session::start_at_camera(const std::optional<glm::dvec3>& centre, double scale) {
  const SceneCamera cam = view_camera(scene_, settings_, width(), height());
  const glm::dvec3 eye(cam.world[3]);
  const glm::dvec3 forward = -glm::normalize(glm::dvec3(cam.world[2]));
  // The orbit's centre: the point of the view ray nearest `centre` (at least a tenth of the
  // scene's size ahead).
  const double along = std::max(glm::dot(centre.value_or(eye + forward) - eye, forward), 0.1 * scale);
  nav_.reset(eye, eye + along * forward, scale);
}

bool Session::has_clip_surface() const {
  try {
    return clip_mesh(scene_, settings_.clip_surface) != nullptr;
  } catch (const Error&) {
    return false;
  }
}

void Session::move_clip_surface(double dx, double dy) {
  const SceneMesh* clip = clip_mesh(scene_, settings_.clip_surface);
  if (!clip) return;
  // The surface follows the cursor in the view plane at its own distance from the eye.
  const glm::dvec3 centre = 0.5 * (glm::dvec3(clip->bounds_min) + glm::dvec3(clip->bounds_max)) + settings_.clip_offset;
  const glm::dvec3 f = glm::normalize(nav_.target() - nav_.eye());
  const double dist = std::max(glm::dot(centre - nav_.eye(), f), 1e-3 * nav_.scale());
  set("clip.offset", point_text(settings_.clip_offset + nav_.view_plane_offset(dx, dy, dist, fov_degrees(), height())));
}

// ---- the worker ----

void Session::submit(std::function<void(uint64_t)> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const uint64_t id = ++job_;
    pending_ = [job = std::move(job), id] { job(id); };
  }
  wake_.notify_all();
}

bool Session::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || pending_;
}

void Session::worker_loop() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_; });
      if (stop_) return;
      job = std::move(pending_);
      pending_ = nullptr;
      running_ = true;
    }
    std::string error;
    try {
      job();
    } catch (const Cancelled&) {
    } catch (const Error& e) {
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
    if (!error.empty()) error_ = error;
  }
}

void Session::restart() {
  if (paused_) return;  // the pass browser holds its frame until resumed
  frame_.reset();
  if (!hw_error_.empty()) {
    FrameResult r;
    r.job = ++job_;
    r.error = hw_error_;
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = r;
    return;
  }
  submit([this, s = frame_settings(), auto_exposure = exposure_auto(), hw = hw_](uint64_t job) {
    run_frame(job, s, hw, auto_exposure);
  });
}

void Session::run_frame(uint64_t job, RenderSettings s, HardwareConfig hw, bool auto_exposure) {
  auto check = [&] {
    if (job_.load() != job) throw Cancelled{};
  };
  auto publish = [&](FrameResult r) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (job_.load() == job) frame_ = std::move(r);
  };
  FrameResult r;
  r.job = job;
  const double t0 = now_ms();
  double sample_start = t0;
  try {
    Context ctx(hw);
    const SceneRenderResult sr = render_scene(ctx, scene_, s, [&](const std::string& stage, int done, int total) {
      check();
      if (stage != "frame") return;
      const double t = now_ms();
      const double last_sample_ms = t - sample_start;
      sample_start = t;
      FrameResult partial;
      partial.job = job;
      partial.samples_done = done;
      partial.samples_total = total;
      partial.figures.ms = last_sample_ms;
      partial.figures.total_ms = t - t0;
      partial.figures.exposure = s.exposure;
      partial.figures.exposure_auto = auto_exposure;
      partial.picture = done == 1 ? color_picture(ctx.read_color(0))
                                  : running_average(ctx.read_accum(), ctx.read_color(0), done, total);
      publish(std::move(partial));
    });
    check();
    const ColorImage img = ctx.read_color(0);
    r.picture = color_picture(img);
    r.color_hash = hex64(fnv1a64(img.data(), img.bytes()));
    r.figures = figures_of(sr, ctx, auto_exposure);
    r.samples_done = r.samples_total = sr.frames;
    const double t = now_ms();
    r.figures.total_ms = t - t0;
    r.figures.ms = r.figures.total_ms / sr.frames;  // the mean sample
    r.complete = true;
  } catch (const Error& e) {
    r.error = e.what();
  }
  publish(std::move(r));
}

std::string Session::take_error() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string e;
  e.swap(error_);
  return e;
}

std::optional<FrameResult> Session::take_frame() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<FrameResult> r;
  r.swap(frame_);
  return r;
}

// ---- the pass browser ----

void Session::pause() {
  paused_ = true;
  paused_trace_.reset();
  submit([this, s = frame_settings(), auto_exposure = exposure_auto(), hw = hw_](uint64_t job) {
    run_pause(job, s, hw, auto_exposure);
  });
}

void Session::resume() {
  paused_ = false;
  paused_trace_.reset();
  restart();
}

void Session::run_pause(uint64_t job, RenderSettings s, HardwareConfig hw, bool auto_exposure) {
  PausedFrame p;
  p.job = job;
  try {
    // As onyx render --dump-passes records it: the frame traced, colour buffer 0 read back.
    Context ctx(hw);
    std::ostringstream trace;
    ctx.start_trace(trace);
    const SceneRenderResult sr = render_scene(ctx, scene_, s, [&](const std::string&, int, int) {
      if (job_.load() != job) throw Cancelled{};
    });
    p.figures = figures_of(sr, ctx, auto_exposure);
    ctx.read_color(0);
    ctx.stop_trace();
    p.trace = trace.str();
    p.passes = pass_end_order(ctx.stats());
  } catch (const Error& e) {
    p.error = e.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_.load() == job) paused_result_ = std::move(p);
}

std::optional<PausedFrame> Session::take_paused() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<PausedFrame> r;
  r.swap(paused_result_);
  if (r && r->error.empty()) paused_trace_ = std::make_shared<const std::string>(r->trace);
  return r;
}

void Session::request_pass(int ordinal) {
  if (!paused_trace_) return;
  submit([this, t = paused_trace_, ordinal](uint64_t job) { run_pass(job, t, ordinal); });
}

void Session::run_pass(uint64_t job, std::shared_ptr<const std::string> trace, int ordinal) {
  PassPictures pics;
  std::istringstream in(*trace);
  ReplayOptions ro;
  ro.on_pass_end = [&](Context& c, int ord, PassKind, const std::string&) {
    if (job_.load() != job) throw Cancelled{};
    if (ord != ordinal) return;
    pics.ordinal = ord;
    pics.color = color_picture(c.read_color(0));
    for (int i = 0; i < c.config().depth_buffers; ++i)
      if (c.has_depth_buffer(i)) pics.depth.emplace_back(i, depth_picture(c.read_depth(i)));
    if (c.has_stencil_buffer()) pics.stencil = stencil_picture(c.read_stencil());
    if (c.has_accum_buffer()) pics.accum = accum_picture(c.read_accum());
    throw ReachedPass{};
  };
  try {
    replay_trace(in, "view", ro);
  } catch (const ReachedPass&) {}
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_.load() == job) pass_ = std::move(pics);
}

std::optional<PassPictures> Session::take_pass() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<PassPictures> r;
  r.swap(pass_);
  return r;
}

void Session::request_pixel(int x, int y) {
  if (!paused_trace_) return;
  submit([this, t = paused_trace_, x, y](uint64_t job) { run_pixel(job, t, x, y); });
}

void Session::run_pixel(uint64_t job, std::shared_ptr<const std::string> trace, int x, int y) {
  std::vector<PixelValues> values;
  std::istringstream in(*trace);
  ReplayOptions ro;
  ro.on_pass_end = [&](Context& c, int, PassKind, const std::string&) {
    if (job_.load() != job) throw Cancelled{};
    values.push_back(c.read_pixel(x, y));
  };
  replay_trace(in, "view", ro);
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_.load() == job) pixel_ = std::move(values);
}

std::optional<std::vector<PixelValues>> Session::take_pixel() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<std::vector<PixelValues>> r;
  r.swap(pixel_);
  return r;
}

}  // namespace onyx::view
