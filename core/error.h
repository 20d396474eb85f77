#pragma once
// The one exception type of metrack (docs/dev/architecture.md#errors: errors that say where).
// Thrown only where an input or a configuration is unusable; outcomes per frame
// are values (std::optional, valid + reason), never exceptions.
#include <stdexcept>
#include <string>

namespace metrack {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace metrack
