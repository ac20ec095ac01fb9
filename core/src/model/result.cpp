#include "comutar/result.hpp"

namespace comutar {

const char* to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kInvalidArgument: return "invalid_argument";
    case ErrorCode::kNotFound: return "not_found";
    case ErrorCode::kAlreadyExists: return "already_exists";
    case ErrorCode::kAbiMismatch: return "abi_mismatch";
    case ErrorCode::kPluginError: return "plugin_error";
    case ErrorCode::kResourceExceeded: return "resource_exceeded";
    case ErrorCode::kFailedPrecondition: return "failed_precondition";
    case ErrorCode::kInternal: return "internal";
  }
  return "unknown";
}

std::string Error::to_string() const { return std::string(comutar::to_string(code_)) + ": " + message_; }

}  // namespace comutar
