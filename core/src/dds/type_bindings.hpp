// Binds information types to their fastddsgen-generated DDS types: how to make the type
// support, and how to convert between a Sample and the generated struct.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "comutar/information_type.hpp"
#include "comutar/result.hpp"

namespace comutar::dds {

struct TypeBinding {
  std::string information_type;  // "robot-pose"
  std::function<eprosima::fastdds::dds::TopicDataType*()> make_type;
  std::function<Status(const Sample&, void* data)> to_dds;
  std::function<std::optional<Sample>(const void* data)> from_dds;
};

// The binding of a built-in information type, or nullptr when the type has no DDS form.
const TypeBinding* find_binding(std::string_view information_type);

}  // namespace comutar::dds
