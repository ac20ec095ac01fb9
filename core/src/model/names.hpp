// Names people type and DDS carries: the nearest known name for a typo, and ROS 2's rules for a
// name that becomes a topic token (robots, action instances, ports).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "comutar/result.hpp"

namespace comutar {

// The candidate nearest to `word` by edit distance, when it is near enough to be a typo (at most
// a third of the word's length, and at least one edit); nullopt otherwise.
std::optional<std::string> nearest_name(std::string_view word, const std::vector<std::string>& candidates);

// "a, b, c" ("none" for an empty list), for the lists of names error messages give.
template <class Names>
std::string join_names(const Names& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out.empty() ? "none" : out;
}

// The robot of a "<robot>/<action instance>" name (a coalition member, a demand's holder).
inline std::string robot_of(const std::string& member) { return member.substr(0, member.find('/')); }

// A name that is one token of a ROS 2 topic name: not empty, letters, digits and underscores only,
// not starting with a digit, no "__" (ROS 2 reserves it). The error says which rule, e.g.
// "robot id 'robot-1': '-' is not allowed in a ROS 2 name (letters, digits, '_')".
Status check_ros2_token(std::string_view what, std::string_view name);

// A ROS 2 namespace is one or more such tokens separated by '/', with an optional leading '/'
// ("r1", "/fleet/r1"). The error says which token breaks which rule.
Status check_ros2_namespace(std::string_view ns);
// The namespace without its leading '/'s ("/fleet/r1" -> "fleet/r1").
std::string normalized_ros2_namespace(std::string_view ns);

}  // namespace comutar
