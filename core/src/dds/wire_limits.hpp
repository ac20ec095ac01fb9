// The largest sample each topic carries, and the history that holds it: every reader and writer
// the data plane creates is bounded by them (issue #17 item 3). A sample larger than its type's
// limit is refused by Fast DDS before anything decodes it (a preallocated history gives each sample
// a buffer of the limit, and a reader drops what does not fit, whole or in fragments); a history
// holds at most its depth. So what a hostile peer can make a reader hold is depth × limit per
// topic, and what it can make the decoder allocate for one sample is bounded by the limit (Fast
// CDR refuses a sequence longer than the bytes left). Writers refuse to write past the limit, with
// the sizes in the error. docs/security.md has the table; dds/wire_limits.cpp the numbers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

namespace comutar::dds {

// Serialized bytes (encapsulation excluded) a sample of the DDS type `type_name` may have
// ("comutar::msg::dds_::TaskStatus_"; a type the table does not name gets kDefaultWireLimit).
inline constexpr std::uint32_t kDefaultWireLimit = 64 * 1024;
std::uint32_t wire_limit(std::string_view type_name);

// Sets `t`'s size to its limit (fastddsgen sizes an unbounded type at 100 elements and 255
// characters a string: megabytes for some, too little for others) and leaves out the type
// information Cyclone DDS 0.10 rejects. Returns `t`.
eprosima::fastdds::dds::TopicDataType* bounded(eprosima::fastdds::dds::TopicDataType* t);

// A table (the task table) holds at most this many entries, one sample each.
inline constexpr std::int32_t kMaxTableEntries = 20000;

// A preallocated history of `depth` samples of the type's size: one buffer allocated up front, more
// as samples wait, never more than `depth` (kMaxTableEntries for a table).
template <class Qos>
void bounded_history(Qos& q, std::int32_t depth, bool table = false) {
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_MEMORY_MODE;
  auto& limits = q.resource_limits();
  limits.max_instances = table ? kMaxTableEntries : 1;
  limits.max_samples_per_instance = table ? 1 : depth;
  limits.max_samples = table ? kMaxTableEntries : depth;
  limits.allocated_samples = 1;
}

// A generated type support whose decoding never throws. fastddsgen's deserialize() catches only
// Fast CDR's NotEnoughMemoryException: a sample with a bad encapsulation header (one a hostile
// peer sends, found by test/fuzz/fuzz_messages) threw BadParamException out of take(), through
// Fast DDS, and ended the process. Decoding that fails is a sample Fast DDS drops.
template <class PubSub>
class NeverThrows final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

// The type support every endpoint of comutar uses: never throwing, bounded.
template <class PubSub>
eprosima::fastdds::dds::TopicDataType* wire_type() {
  return bounded(new NeverThrows<PubSub>());
}

// Why `bytes` of `type_name` cannot be written on `topic` (a writer checks its type's m_typeSize
// first: this is for the error): "" when they fit.
std::string past_wire_limit(const std::string& topic, std::string_view type_name, std::size_t bytes);

}  // namespace comutar::dds
