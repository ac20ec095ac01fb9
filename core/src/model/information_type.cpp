#include "comutar/information_type.hpp"

namespace comutar {

InformationTypeRegistry InformationTypeRegistry::with_builtins() {
  InformationTypeRegistry r;
  // Nominal sizes are the CDR size of a typical sample (header + payload), used for φ_comm.
  // A scan or an obstacle set is about no particular target: a query's id selects the producing
  // robot (its topic), not a field.
  (void)r.add({"range-data", "a planar laser scan", "comutar::msg::dds_::RangeData_", 72 + 360 * 4, "", "origin_x",
               "origin_y"});
  (void)r.add({"robot-pose", "a robot's planar pose with covariance", "comutar::msg::dds_::RobotPose_", 136,
               "robot_id", "x", "y"});
  (void)r.add({"box-pose", "a box's planar pose and size", "comutar::msg::dds_::BoxPose_", 104, "box_id", "x", "y"});
  (void)r.add({"obstacles", "obstacles as circles in a frame", "comutar::msg::dds_::Obstacles_", 32 + 64 * 24, "", "",
               ""});
  (void)r.add({"velocity-command", "a planar drive command", "comutar::msg::dds_::VelocityCommand_", 40, "robot_id", "",
               ""});
  return r;
}

Status InformationTypeRegistry::add(InformationType type) {
  if (type.name.empty() || type.name == kAnyType) {
    return Error(ErrorCode::kInvalidArgument, "information type name '" + type.name + "' is not allowed");
  }
  if (types_.count(type.name) != 0) {
    return Error(ErrorCode::kAlreadyExists, "information type '" + type.name + "' is already registered");
  }
  std::string key = type.name;
  types_.emplace(std::move(key), std::move(type));
  return {};
}

const InformationType* InformationTypeRegistry::find(std::string_view name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> InformationTypeRegistry::names() const {
  std::vector<std::string> out;
  out.reserve(types_.size());
  for (const auto& [name, type] : types_) out.push_back(name);
  return out;
}

}  // namespace comutar
