// Errors at the API edge: a message a user can act on, naming the call and the value.
#pragma once

#include <stdexcept>
#include <string>

namespace onyx {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace onyx
