// The check of an error at the API edge: a call throws onyx::Error and its message names every
// part a user needs (the section, the bits, the --hw key to change).
#pragma once

#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "framebuffer/error.hpp"

namespace onyx::test {

// Expects `fn` to throw onyx::Error whose message contains every one of `parts`.
template <typename F>
void expect_error(F&& fn, std::initializer_list<const char*> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected onyx::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

// The message of the onyx::Error that `fn` throws, or "" if it throws none.
template <typename F>
std::string error_message(F&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace onyx::test
