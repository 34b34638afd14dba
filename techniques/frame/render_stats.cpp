#include "techniques/frame/render_stats.hpp"

#include <sstream>

#include "io/stats_json.hpp"
#include "techniques/frame/frame_figures.hpp"

namespace onyx {

nlohmann::json frame_stats_json(const FrameStats& stats, const HardwareConfig& hw, const std::string& color_hash,
                                double ms) {
  nlohmann::json j;
  j["time_ms"] = ms;
  j["color_hash"] = color_hash;
  j["hardware"] = hardware_json(hw);
  j["passes"] = passes_json(stats);
  j["units"] = counters_json(stats.total);
  j["pass_list"] = pass_list_json(stats);
  return j;
}

nlohmann::json requirements_json(const std::vector<TechniqueRequirement>& reqs,
                                 const std::vector<std::string>& pinned) {
  nlohmann::json j;
  nlohmann::json rj = nlohmann::json::array();
  for (const TechniqueRequirement& t : reqs)
    rj.push_back({{"technique", t.technique},
                  {"depth_buffers", t.req.depth_buffers},
                  {"stencil_bits", t.req.stencil_bits},
                  {"color_buffers", t.req.color_buffers},
                  {"accumulation", t.req.accumulation},
                  {"float_color", t.req.float_color}});
  j["hardware_requirements"] = rj;
  j["hardware_pinned"] = pinned;
  return j;
}

nlohmann::json transparency_json(const TransparencyResult& tr) {
  return {{"method", to_string(tr.method)},
          {"iterations", tr.iterations},
          {"layers", tr.layers},
          {"complete", tr.complete},
          {"drawn_per_iteration", tr.drawn}};
}

nlohmann::json scene_stats_json(const std::string& name, const SceneRenderResult& sr, const RenderSettings& s,
                                const std::vector<std::string>& warnings) {
  nlohmann::json extra;
  nlohmann::json& sc = extra["scene"];
  sc["name"] = name;
  sc["meshes_drawn"] = sr.meshes_drawn;
  sc["triangles"] = sr.triangles;
  sc["lights_used"] = sr.lights_used;
  sc["lights_ignored"] = sr.lights_ignored;
  sc["transparent_meshes"] = sr.transparent_meshes;
  sc["line_segments"] = sr.line_segments;
  sc["points"] = sr.points;
  sc["camera"] = sr.prepared.camera;
  sc["default_lights"] = sr.prepared.default_lights;
  sc["warnings"] = warnings;
  nlohmann::json decisions = nlohmann::json::array();
  for (const MaterialDecision& d : sr.prepared.materials)
    decisions.push_back({{"mesh", d.mesh},
                         {"source", d.source},
                         {"material", d.material},
                         {"drawn_as", to_string(d.kind)},
                         {"rule", d.rule},
                         {"refused", d.refused}});
  sc["standard_materials"] = decisions;
  if (sr.shadows_active) {
    const ShadowOptions& so = s.shadows;
    nlohmann::json& sh = extra["shadows"];
    sh["method"] = to_string(so.method);
    sh["two_sided"] = so.two_sided;
    sh["volumes_built"] = sr.shadows.volumes_built;
    sh["volumes_reused"] = sr.shadows.volumes_reused;
    sh["caps"] = sr.shadows.caps;
    sh["volume_passes"] = sr.shadows.volume_passes;
    sh["two_sided_passes_saved"] = sr.shadows.two_sided_saved;
    sh["complexity"] = sr.shadows.complexity;
    sh["volumes_reclassified"] = sr.shadows.volumes_reclassified;
    sh["light_volumes"] = sr.shadows.light_volumes;
    sh["light_volumes_culled"] = sr.shadows.light_volumes_culled;
    sh["prisms_skipped"] = sr.shadows.prisms_skipped;
    sh["shad_zero"] = sr.shadows.shad_zero;
    sh["shad_min"] = sr.shadows.shad_min;
    sh["volumes_jittered"] = sr.shadows.volumes_jittered;
    // The generations measured (the lights lit with shadow volumes, light volumes apart) beside
    // section 7.2's count (techniques/frame/frame_figures.hpp).
    sh["generations"] = sr.shadows.generations;
    sh["generations_predicted"] = shadow_generations_predicted(sr);
  }
  if (sr.specular_active) {
    const SpecularOptions& so = s.specular;
    nlohmann::json& sp = extra["specular"];
    sp["faces"] = sr.specular_faces;
    sp["depth"] = so.depth;
    sp["viewpoint"] = to_string(so.viewpoint);
    sp["correction"] = to_string(so.correction);
    sp["images"] = sr.specular.images;
    sp["wholly_reflective"] = sr.specular.wholly_reflective;
    sp["translucent_samples"] = sr.specular.translucent_samples;
    sp["fresnel"] = so.fresnel;
    sp["reflections"] = sr.specular.reflections;
    sp["reflections_skipped"] = sr.specular.reflections_skipped;
    nlohmann::json levels = nlohmann::json::array();
    for (const SpecularLevelCount& l : sr.specular.levels)
      levels.push_back({{"level", l.level},
                        {"images", l.images},
                        {"culled", l.culled},
                        {"view_culled", l.view_culled},
                        {"reflections", l.reflections},
                        {"predicted", l.predicted}});
    sp["levels"] = levels;
    const SceneRenderResult::InImages& bi = sr.blended_in_images;
    if (bi.by_method + bi.by_sort > 0)
      sp["blended_in_images"] = {{"method", to_string(s.effective_method())},
                                 {"by_method", bi.by_method},
                                 {"by_sort", bi.by_sort},
                                 {"sort_reason", bi.sort_reason}};
  }
  nlohmann::json& il = extra["illumination"];
  il["lighting_model"] = to_string(s.lighting_model);
  il["per_pixel"] = s.per_pixel_lighting();
  il["frames"] = sr.frames;
  il["soft_shadows"] = {{"samples", s.soft_samples},
                        {"pattern", to_string(s.soft_pattern)},
                        {"jitter", to_string(s.shadows.jitter)},
                        {"radius", s.soft_radius}};
  il["aa"] = {{"samples", s.aa_samples}, {"pattern", to_string(s.aa_pattern)}};
  il["indirect"] = to_string(s.indirect);
  il["exposure"] = sr.prepared.exposure;
  il["exposure_auto"] = s.exposure < 0.0f;
  if (const ExposureMeter& m = sr.prepared.meter; m.metered)
    il["exposure_meter"] = {{"preview", {m.width, m.height}},
                            {"covered_pixels", m.covered},
                            {"lit_pixels", m.lit},
                            {"luminance_mean", m.luminance_mean},
                            {"luminance_p99", m.luminance_p99},
                            {"percentile", kMeterPercentile},
                            {"target", kMeterTarget},
                            {"value_p99", m.value_p99}};  // no time: the block is the frame's, deterministic
  if (s.indirect == IndirectTerm::Radiosity)
    il["radiosity"] = {{"patches", sr.radiosity.patches},
                       {"shots", sr.radiosity.shots},
                       {"unshot_fraction", sr.radiosity.unshot_fraction},
                       {"apply", to_string(s.radiosity_apply)},
                       {"patch_size", s.radiosity_patch},
                       {"lights_left_out", sr.radiosity.lights_left_out},
                       {"ambient", {sr.radiosity.ambient.r, sr.radiosity.ambient.g, sr.radiosity.ambient.b}},
                       {"ms", sr.radiosity.ms}};
  if (sr.transparent_meshes > 0) extra["transparency"] = transparency_json(sr.transparency);
  return extra;
}

std::string frame_sees_nothing(const Scene& scene, const FrameStats& stats) {
  if ((scene.meshes.empty() && scene.lines.empty()) || stats.total.raster_fragments != 0) return {};
  return "the camera sees nothing of the scene (no fragment was drawn): the picture is the background alone";
}

std::string scene_summary(const SceneRenderResult& sr, const RenderSettings& s) {
  std::ostringstream line;
  line << sr.meshes_drawn << " meshes, " << sr.triangles << " triangles, " << sr.lights_used << " lights, ";
  if (sr.shadows_active)
    line << "shadows " << to_string(s.shadows.method) << " (" << sr.shadows.volumes_built << " volumes built, "
         << sr.shadows.volumes_reused << " reused), ";
  if (sr.specular_active)
    line << sr.specular.images << " specular images (" << sr.specular_faces << " faces, depth " << s.specular.depth
         << "), ";
  if (s.indirect == IndirectTerm::Radiosity)
    line << "radiosity " << sr.radiosity.patches << " patches " << sr.radiosity.shots << " shots, ";
  if (sr.frames > 1) line << sr.frames << " frames accumulated, ";
  return line.str();
}

}  // namespace onyx
