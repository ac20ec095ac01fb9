// Binds information types to their fastddsgen-generated DDS types: how to make the type
// support, and how to convert between a Sample and the generated struct.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "comutar/information_type.hpp"
#include "comutar/result.hpp"

namespace comutar::dds {

struct TypeBinding {
  std::string information_type;  // "robot-pose"
  std::function<eprosima::fastdds::dds::TopicDataType*()> make_type;  // wrap in wire_limits.hpp's bounded()
  std::function<Status(const Sample&, void* data)> to_dds;
  std::function<std::optional<Sample>(const void* data)> from_dds;
  // A device's topic (ROS 2's odometry, scan, cmd_vel, map: dataplane/ros2_messages.hpp), not an
  // information type actions exchange: it needs no entry in the information type registry.
  bool device_topic = false;
};

// The bindings of the standard ROS 2 messages a robot's devices speak (dds/ros2_bindings.cpp).
std::vector<TypeBinding> ros2_bindings();

// Fills `b`'s conversions from two functions between C++ struct T and generated struct D; the
// sample's stamp is T's `stamp` (0 for a type without one, as geometry_msgs/Twist).
template <class T, class D>
void convert_with(TypeBinding& b, void (*to)(const T&, D&), T (*from)(const D&)) {
  b.to_dds = [to](const Sample& s, void* data) -> Status {
    const T* v = s.get<T>();
    if (v == nullptr) {
      return Error(ErrorCode::kInvalidArgument, "sample of type " + s.type() + " written as " +
                                                    std::string(InformationTypeOf<T>::name));
    }
    to(*v, *static_cast<D*>(data));
    return {};
  };
  b.from_dds = [from](const void* data) -> std::optional<Sample> {
    T v = from(*static_cast<const D*>(data));
    double stamp = 0.0;
    if constexpr (requires { v.stamp; }) stamp = v.stamp;
    return Sample::of(std::move(v), stamp);
  };
}

// The binding of a built-in information type, or nullptr when the type has no DDS form.
const TypeBinding* find_binding(std::string_view information_type);

}  // namespace comutar::dds
