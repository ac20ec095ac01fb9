#include "model/names.hpp"

#include <algorithm>
#include <cctype>

namespace comutar {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::optional<std::string> nearest_name(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d > 0 && d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

Status check_ros2_token(std::string_view what, std::string_view name) {
  const std::string head = std::string(what) + " '" + std::string(name) + "': ";
  if (name.empty()) return Error(ErrorCode::kInvalidArgument, std::string(what) + " is empty");
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_') {
      return Error(ErrorCode::kInvalidArgument,
                   head + "'" + std::string(1, c) + "' is not allowed in a ROS 2 name (letters, digits, '_')");
    }
  }
  if (std::isdigit(static_cast<unsigned char>(name.front())) != 0) {
    return Error(ErrorCode::kInvalidArgument, head + "a ROS 2 name must not start with a digit");
  }
  if (name.find("__") != std::string_view::npos) {
    return Error(ErrorCode::kInvalidArgument, head + "a ROS 2 name must not contain \"__\"");
  }
  return {};
}

std::string normalized_ros2_namespace(std::string_view ns) {
  while (!ns.empty() && ns.front() == '/') ns.remove_prefix(1);
  return std::string(ns);
}

Status check_ros2_namespace(std::string_view ns) {
  const std::string n = normalized_ros2_namespace(ns);
  if (n.empty()) return Error(ErrorCode::kInvalidArgument, "namespace '" + std::string(ns) + "' is empty");
  std::size_t start = 0;
  while (start <= n.size()) {
    const std::size_t end = n.find('/', start);
    const std::string token = n.substr(start, end == std::string::npos ? std::string::npos : end - start);
    COMUTAR_RETURN_IF_ERROR(check_ros2_token("namespace '" + std::string(ns) + "': token", token));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

}  // namespace comutar
