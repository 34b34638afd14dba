// Progressive-refinement (shooting) radiosity as a CPU preprocess: the indirect diffuse term of
// section 6.3 ("Indirect Illumination"). The dissertation discards the first iteration (the direct
// diffuse light that pipeline rendering already draws) and renders the rest, the indirect term,
// in place of the ambient-only first pass. This module computes both per patch; it draws nothing
// and uses no Context.
//
// Method: Cohen, Chen, Wallace and Greenberg 1988 (shoot the patch with the most unshot power,
// ties to the lowest index), with form factors cast as rays with Embree as in Wallace, Elmquist
// and Haines 1989, but with the exact point-to-polygon form factor (Baum, Rushmeier and Winget
// 1989) in place of their small-disc term:
//   F(x -> i) = F_polygon(x, patch i clipped to the half-space above x's plane) * V(x, i)
//   F_polygon = the closed form of Lambert's contour integral, exact for any distance (so two
//               patches sharing an edge get the right transfer, where a disc term is biased);
//   V(x, i)   = sum_k w_k vis(x, s_k) / sum_k w_k over the shooter's `shooter_samples` points
//               s_k (one uniform seeded point in each of N equal-area compact strata: equal
//               intervals of the triangle's Sierpinski curve), w_k = cos_i cos_x / r^2, vis by an
//               Embree occlusion ray. Unoccluded, V = 1 exactly; occluded, V -> the true fraction as the
//               sample count grows.
//   F(j -> i) = sum_m w_m F(x_m -> i) over a fixed quadrature of `receiver_points` points x_m on
//               the receiving patch j. Shooting i's unshot radiosity dB_i then gives
//               dB_j = rho_j dB_i F(j -> i)          (= rho_j dB_i F(i -> j) A_i / A_j),
//               so the reciprocity factor A_i / A_j is implicit in gathering at j.
// Direct light from a point light, the same way: the patch's mean irradiance unoccluded is exact,
// intensity * (the solid angle the patch subtends at the light) / area, times the visibility of
// the light from the receiver points (an occlusion ray each), weighted by their cos / d^2.
//
// Conventions:
// - A patch is a one-sided planar triangle: it emits, reflects and receives on its front side,
//   the side its normal (v1 - v0) x (v2 - v0) points to. Every patch blocks rays from both sides.
// - B (total, direct) is radiant exitance, W/m^2 in whatever unit the lights and emission use,
//   per colour channel, and INCLUDES the patch's own emission. direct = emission + the first
//   bounce (light from the point lights, and from each emitting patch shot once, reflected once).
//   indirect() = total - direct: everything reflected two or more times (section 6.3's term).
// - Power is per channel: B times area, in the same units times m^2.
// - Results are a pure function of (patches, lights, options minus `threads`): bit-identical for
//   any thread count (each receiver's transfer is computed alone and summed in patch order).
// - Errors (onyx::Error, naming solve_radiosity and the patch, light or option): a zero-area or
//   non-finite patch, reflectance outside [0, 1), negative or non-finite emission, a non-finite
//   light or one of negative intensity, shooter_samples < 1, receiver_points not 1, 3 or 6,
//   negative shots / max_shots / threads, a negative or non-finite threshold.
//
// Not implemented: meshing (patches are given), substructuring or adaptive subdivision, an ambient
// term for the unshot power, interpolation to vertices (B is constant per patch), specular
// transfer, area lights other than emitting patches.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

namespace onyx {

struct RadiosityPatch {  // one planar triangle patch (world space), front side = (v1-v0)x(v2-v0)
  glm::dvec3 v[3];
  glm::dvec3 reflectance{0.5};  // diffuse rho per channel in [0, 1)
  glm::dvec3 emission{0.0};     // emitted radiant exitance (the units of B), >= 0
};

struct RadiosityLight {  // a point light: irradiance at distance d, incidence theta = intensity cos(theta) / d^2
  glm::dvec3 position{0.0};
  glm::dvec3 intensity{1.0};
  // A spot light as the lighting unit has it (GL's): intensity times cos(a)^spot_exponent inside
  // the cone cos(a) >= spot_cos_cutoff about spot_direction, 0 outside; a zero direction: none.
  glm::dvec3 spot_direction{0.0};
  double spot_cos_cutoff = -1.0;
  double spot_exponent = 0.0;
};

struct RadiosityOptions {
  int shots = 0;             // shooting iterations after the first bounce; 0 = until the unshot
                             // power < threshold * the power shot in all (or max_shots)
  double threshold = 1e-3;   // convergence test for shots == 0 (summed over the three channels)
  int max_shots = 100000;    // cap for shots == 0
  int shooter_samples = 16;  // points on the shooting patch for the visibility of a form factor
  int receiver_points = 3;   // quadrature points on a receiving patch: 1 (centroid), 3 (degree 2)
                             // or 6 (degree 4); also where direct light is evaluated
  uint64_t seed = 1;         // the shooter samples' random stream
  int threads = 0;           // 0 = hardware concurrency; the result does not depend on it
};

struct RadiositySolution {
  std::vector<glm::dvec3> total;             // B per patch: emission + all reflected light
  std::vector<glm::dvec3> direct;            // emission + the first bounce (what a direct-lighting renderer draws)
  std::vector<glm::dvec3> indirect() const;  // total - direct: the section 6.3 indirect term

  int shots = 0;               // shooting iterations done after the first bounce
  double unshot_fraction = 0;  // power_unshot / the power shot in all (first bounce included), channels summed

  // Energy bookkeeping, per channel. power_in = the point lights' power reaching patches + the
  // patches' emitted power. Every shot's power goes to the receivers (absorbed: (1 - rho) of it,
  // unshot: rho of it) or escapes; power_escaped is the shot power no patch received (1 - the
  // form-factor row sum): light leaving an open scene, and in a closed one the form-factor error.
  // power_in = power_absorbed + power_unshot + power_escaped up to rounding.
  glm::dvec3 power_in{0.0}, power_absorbed{0.0}, power_unshot{0.0}, power_escaped{0.0};
};

// Solves for B per patch. progress(shot, unshot_fraction) is called with shot 0 after the first
// bounce and after every shot that follows.
RadiositySolution solve_radiosity(const std::vector<RadiosityPatch>& patches, const std::vector<RadiosityLight>& lights,
                                  const RadiosityOptions& opt,
                                  const std::function<void(int shot, double unshot_fraction)>& progress = {});

// The exact form factor from a differential area at x with unit normal n to the triangle tri
// (front side (tri[1]-tri[0])x(tri[2]-tri[0])), unoccluded: the part of tri below x's plane is
// clipped away, and 0 if x is behind tri. Exposed for the tests.
double point_triangle_form_factor(const glm::dvec3& x, const glm::dvec3& n, const glm::dvec3 (&tri)[3]);

}  // namespace onyx
