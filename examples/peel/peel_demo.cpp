// peel_demo [DEPTH_BUFFERS [LAYERS]]: the peel example on tests/support's staggered layers,
// printing what it did as JSON: layers, the fragments of each depth pass, and passes by kind.
#include <cstdlib>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "examples/peel/peel.hpp"
#include "io/stats_json.hpp"
#include "tests/support/layers.hpp"

int main(int argc, char** argv) {
  using namespace onyx;
  const int zbuffers = argc > 1 ? std::atoi(argv[1]) : 3;
  const int k = argc > 2 ? std::atoi(argv[2]) : 6;
  if (zbuffers < 2 || zbuffers > 4 || k < 1 || k > 64) {
    std::cerr << "usage: peel_demo [DEPTH_BUFFERS 2..4 [LAYERS 1..64]]\n";
    return 2;
  }
  try {
    const test::Layers s = test::make_layers(k);
    Context ctx(test::layers_hw(zbuffers, 16, 0));
    test::pixel_projection(ctx, test::kLayersW, test::kLayersH);
    const peel::Result r = peel::peel(
        ctx,
        [&](Context& c) {
          for (const test::Quad& q : s.opaque) q.draw(c);
        },
        [&](Context& c) {
          for (const test::Quad& q : s.transparent) q.draw(c);
        },
        64);
    nlohmann::json j;
    j["depth_buffers"] = zbuffers;
    j["tz_roles"] = r.static_opaque;
    j["layers"] = r.layers;
    j["complete"] = r.complete;
    j["fragments"] = r.fragments;
    j["passes"] = passes_json(ctx.stats());
    std::cout << j.dump(2) << "\n";
  } catch (const Error& e) {
    std::cerr << "peel_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
