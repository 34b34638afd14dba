// Errors at the API edge: a message a user can act on, naming the call and the value.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace onyx {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// A word of the input as a message quotes it: whole up to 40 characters, else its first 40, "..."
// and its length, so that a 200 MB word is not copied to stderr.
inline std::string excerpt(std::string_view word) {
  constexpr size_t kMax = 40;
  if (word.size() <= kMax) return std::string(word);
  return std::string(word.substr(0, kMax)) + "... (" + std::to_string(word.size()) + " characters)";
}

}  // namespace onyx
