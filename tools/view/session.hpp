// onyx view's state and its renderer, apart from the window (tools/view/app.cpp draws it):
// - the settings as text, key by key (what --set gave, then the panel's edits), applied in order
//   to a RenderSettings, and the hardware keys pinned (--hw); an invalid edit is kept with its
//   error and not applied;
// - the camera (Navigator), written into camera.position and camera.target once moved;
// - the exposure: with lighting.exposure=auto (the default) metered once (scene_exposure) when
//   the session starts, when a setting changes and when asked (meter_again), not when the camera
//   moves or the clipping surface is dragged: every frame is drawn at that value, pinned as
//   lighting.exposure=VALUE, so the picture does not pump as the view moves and no frame draws
//   the meter's preview; lighting.exposure=VALUE fixes it;
// - the image size: the window's, the scene camera's aspectRatio setting the size not given
//   (camera_image_size, as onyx render's); the projection keeps the camera's vertical field of
//   view and takes the window's aspect;
// - a worker thread that owns the Context: one job at a time, a newer job cancelling the
//   running one (a frame, the pass list of a paused frame, one pass's pictures, one pixel's
//   history). A frame of several samples (aa.samples, soft_shadows.samples: section 6.1.2's
//   jittered frames) is shown after each sample, the accumulation buffer scaled by
//   samples / done, and is complete when render_scene returns: its colour buffer is then the
//   picture `onyx render` draws from the same settings (command_line()).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "io/image_io.hpp"
#include "pipeline/api.hpp"
#include "scenes/scene.hpp"
#include "techniques/frame/scene_render.hpp"
#include "techniques/frame/settings.hpp"
#include "tools/view/navigation.hpp"

namespace onyx::view {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

// The numbers of --stats that the heads-up display shows (tools/onyx.cpp writes the same ones).
struct Figures {
  double ms = 0.0;        // the last sample's frame (one jittered frame)
  double total_ms = 0.0;  // every sample so far
  int passes = 0;         // scoped passes of one frame
  int passes_by_kind[kPassKindCount] = {};
  int64_t specular_images = 0, specular_predicted = 0;
  int64_t shadow_generations = 0, shadow_generations_predicted = 0;
  int transparency_iterations = 0, transparency_layers = 0;
  bool transparent = false, specular = false, shadows = false;
  int shad_zero = 0, shad_min = 0;  // the shadow volumes' stencil levels (chapter 4)
  double bytes_per_pixel = 0.0;     // framebuffer_memory of the configuration used
  uint64_t fragments = 0;
  float exposure = 1.0f;      // the exposure the frame was drawn at (pinned: Session::exposure())
  bool exposure_auto = true;  // metered (lighting.exposure=auto), or fixed by lighting.exposure
  std::string camera;
};

// One pass of a paused frame, in the order the passes ended (the --dump-passes numbering).
struct PassEntry {
  int ordinal = 0;
  PassKind kind = PassKind::Other;
  std::string label;
  int depth = 0;
  uint64_t commands = 0;
  UnitCounters counters;
};

// The buffers after one pass (the pass browser's pictures: --dump-passes' for colour and stencil).
struct PassPictures {
  int ordinal = -1;
  Picture color;
  std::vector<std::pair<int, Picture>> depth;  // (Z buffer, picture) of each allocated one
  std::optional<Picture> stencil, accum;
};

// What the worker has made; read with Session::take_* on the window's thread.
struct FrameResult {
  uint64_t job = 0;
  Picture picture;
  int samples_done = 0, samples_total = 1;
  bool complete = false;
  std::string color_hash;  // of the complete frame, as --stats writes it
  Figures figures;
  std::string error;  // the frame could not be drawn (the message; the picture is then empty)
};

struct PausedFrame {
  uint64_t job = 0;
  std::string trace;  // the frame's command stream (docs/trace.md), replayed for every picture
  std::vector<PassEntry> passes;
  Figures figures;  // of the recorded frame
  std::string error;
};

struct ViewOptions {
  std::string scene;  // a bundled scene name or a .gltf/.glb file
  KeyValues sets;     // --set, in order
  KeyValues hw_sets;  // --hw (and --threads, --tile)
  // --width, --height; a size not given follows the scene camera's aspectRatio (Session::width()).
  int width = 640, height = 480;
  bool width_given = false, height_given = false;
  int samples = 8;  // the refinement budget: aa.samples unless --set gives it
  uint64_t max_bytes = 0;
};

class Session {
 public:
  explicit Session(const ViewOptions& options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Scene& scene() const { return scene_; }
  const ViewOptions& options() const { return options_; }
  // The image size: the options' with the scene camera's aspectRatio (camera_image_size).
  int width() const { return width_; }
  int height() const { return height_; }
  // One line on the image size and where it comes from (the viewer prints it): the camera's
  // aspect, or the options' size kept (camera_image_size's note).
  const std::string& size_line() const { return size_line_; }

  // ---- settings ----
  // The text of a key as set, or empty when it is at its default.
  std::string value_of(const std::string& key) const;
  // Sets (or with an empty value, unsets) a key; returns the error (empty: applied).
  std::string set(const std::string& key, const std::string& value);
  std::string set_hw(const std::string& key, const std::string& value);  // empty value: unpin
  const KeyValues& sets() const { return sets_; }
  const KeyValues& hw_sets() const { return hw_sets_; }
  // The settings as set (lighting.exposure as given: -1 for auto); frames are drawn from
  // frame_settings(): these with the exposure pinned at exposure().
  const RenderSettings& settings() const { return settings_; }
  RenderSettings frame_settings() const;
  // The configuration the frame uses: fit_hardware to the scene's needs, the pinned keys kept.
  const HardwareConfig& hardware() const { return hw_; }
  const std::string& hardware_error() const { return hw_error_; }
  // onyx render's arguments for the picture the window shows when complete (SCENE --width
  // --height --set ... --hw ...; with auto exposure, --set lighting.exposure= the metered value,
  // which onyx render would meter again from a moved camera).
  std::vector<std::string> command_line() const;

  // ---- the exposure ----
  // The exposure every frame is drawn at: lighting.exposure's value, or the last meter's.
  float exposure() const { return exposure_; }
  bool exposure_auto() const { return settings_.exposure < 0.0f; }
  // What the last meter measured (metered false when lighting.exposure fixes the exposure), and
  // whether the view moved since (the exposure is then an earlier view's).
  const ExposureMeter& meter() const { return meter_; }
  bool moved_since_meter() const { return moved_since_meter_; }
  // Meter again from the current view (auto only) and restart the frame; returns whether the
  // exposure changed.
  bool meter_again();

  // ---- the camera ----
  Navigator& navigator() { return nav_; }
  double fov_degrees() const;
  // After the navigator moved: camera.position and camera.target follow it.
  void camera_moved();
  // camera.index=N (the navigator restarts at that camera); returns the error.
  std::string select_camera(int index);
  // The scene's clipping surface (chapter 8), if it has one: dragging moves clip.offset.
  bool has_clip_surface() const;
  void move_clip_surface(double dx_pixels, double dy_pixels);

  // ---- the renderer ----
  // Starts the frame of the current settings (cancelling what runs). Every change calls it.
  void restart();
  // The newest result of the current frame since the last call, if any.
  std::optional<FrameResult> take_frame();
  // Pause: the current settings' frame recorded and its passes listed (replayed once).
  void pause();
  bool paused() const { return paused_; }
  void resume();
  std::optional<PausedFrame> take_paused();
  // The buffers after pass `ordinal` of the paused frame.
  void request_pass(int ordinal);
  std::optional<PassPictures> take_pass();
  // One pixel's values in every buffer after each pass of the paused frame.
  void request_pixel(int x, int y);
  std::optional<std::vector<PixelValues>> take_pixel();
  // Whether a job runs or waits.
  bool busy() const;
  // The last job's failure (a replay refused, a buffer read outside the frame), once.
  std::string take_error();
  // The job numbers: a result belongs to the latest when its job equals current_job().
  uint64_t current_job() const { return job_.load(); }

 private:
  // The settings and the fitted hardware from the keys; meters the exposure when the keys other
  // than the navigation's (camera.position, camera.target, clip.offset) changed, or `meter`.
  void apply(bool meter = false);
  // The navigator at the frame's camera, orbiting the point of its view nearest `centre`.
  void start_at_camera(const std::optional<glm::dvec3>& centre, double scale);
  void submit(std::function<void(uint64_t)> job);
  void worker_loop();
  void run_frame(uint64_t job, RenderSettings s, HardwareConfig hw, bool auto_exposure);
  void run_pause(uint64_t job, RenderSettings s, HardwareConfig hw, bool auto_exposure);
  void run_pass(uint64_t job, std::shared_ptr<const std::string> trace, int ordinal);
  void run_pixel(uint64_t job, std::shared_ptr<const std::string> trace, int x, int y);

  ViewOptions options_;
  Scene scene_;
  KeyValues sets_, hw_sets_;
  RenderSettings settings_;
  int width_ = 0, height_ = 0;
  std::string size_line_;
  float exposure_ = 1.0f;
  ExposureMeter meter_;
  bool moved_since_meter_ = false;
  std::string metered_keys_;  // the keys (navigation's left out) the exposure was metered for
  bool metered_ = false;
  HardwareConfig hw_;
  std::string hw_error_;
  Navigator nav_;
  bool paused_ = false;
  std::shared_ptr<const std::string> paused_trace_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::function<void()> pending_;
  bool running_ = false, stop_ = false;
  std::atomic<uint64_t> job_{0};
  std::optional<FrameResult> frame_;
  std::optional<PausedFrame> paused_result_;
  std::optional<PassPictures> pass_;
  std::optional<std::vector<PixelValues>> pixel_;
  std::string error_;
  std::thread worker_;
};

}  // namespace onyx::view
