// Files and JSON people hand to comutar (manifests, worlds, tasks), read defensively: only a
// regular file, at most kMaxInputFile bytes (a FIFO would block forever, /dev/zero never end),
// and JSON whose numbers fit a double, each error naming where it is.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "comutar/result.hpp"

namespace comutar {

inline constexpr std::size_t kMaxInputFile = 16u << 20;  // 16 MiB: the largest manifest shipped is 4 KiB

// The file's text; an error when it is missing, not a regular file, larger than `limit`, or
// unreadable. The message starts with the file's name.
Result<std::string> read_input_file(const std::filesystem::path& file, std::size_t limit = kMaxInputFile);

// The JSON text parsed; an error "<json pointer>: <why>" when it is malformed ("/: malformed
// JSON: ...") or a number overflows a double ("/kinematics/max_linear_velocity: the number 1e400
// does not fit a double"). Never throws.
Result<nlohmann::json> parse_json_input(const std::string& text);

}  // namespace comutar
