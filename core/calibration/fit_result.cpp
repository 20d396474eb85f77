#include "core/calibration/fit_result.h"

namespace metrack::calibration {

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::converged:
      return "converged";
    case StopReason::max_iterations:
      return "max_iterations";
    case StopReason::line_search_failed:
      return "line_search_failed";
    case StopReason::cancelled:
      return "cancelled";
  }
  return "unknown";
}

}  // namespace metrack::calibration
