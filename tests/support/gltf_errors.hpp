// What loading a glTF file says: the onyx::Error's message, or why there was none, and
// EXPECT_CONTAINS for asserting on it (the malformed-file and scene tests).
#pragma once

#include <exception>
#include <string>

#include <gtest/gtest.h>

#include "framebuffer/error.hpp"
#include "scenes/gltf_loader.hpp"

namespace onyx::test {

inline std::string error_of(const std::string& path, const GltfLimits& limits = {}) {
  try {
    load_gltf(path, limits);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT AN onyx::Error: ") + e.what();
  }
  return "no error";
}

}  // namespace onyx::test

#define EXPECT_CONTAINS(hay, needle) EXPECT_NE(std::string(hay).find(needle), std::string::npos) << "message: " << (hay)
