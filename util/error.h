// Error type and precondition checks shared by every stage.
//
// Errors carry their context (file, key, pair, ...) in the message so that a
// one-line report to the user names what went wrong and where.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace sceneglue {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace internal {
template <typename... Args>
std::string Concat(const Args&... args) {
  std::ostringstream stream;
  (stream << ... << args);
  return stream.str();
}
}  // namespace internal

}  // namespace sceneglue

// Throws sceneglue::Error with the streamed message when `condition` is false.
#define SG_CHECK(condition, ...)                                            \
  do {                                                                      \
    if (!(condition)) {                                                     \
      throw ::sceneglue::Error(::sceneglue::internal::Concat(__VA_ARGS__)); \
    }                                                                       \
  } while (false)

#define SG_THROW(...) throw ::sceneglue::Error(::sceneglue::internal::Concat(__VA_ARGS__))
