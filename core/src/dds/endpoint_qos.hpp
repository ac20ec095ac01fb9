// A connection's QoS (dataplane/connection_qos.hpp) as Fast DDS endpoint QoS, on top of the
// publisher's or subscriber's defaults (which a Fast DDS XML profile may have set).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "dataplane/connection_qos.hpp"
#include "dds/channel.hpp"
#include "dds/participant_qos.hpp"

namespace comutar::dds {

template <class Qos>
void apply_common(Qos& q, const ConnectionQos& c) {
  namespace fdds = eprosima::fastdds::dds;
  q.reliability().kind = c.reliability == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                                 : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = c.durability == Durability::kTransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                    : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = static_cast<int32_t>(c.history_depth);
  bounded_history(q, q.history().depth);
  if (c.deadline) q.deadline().period = duration(*c.deadline);
}

// Liveliness: automatic, with the participant's lease (`lease` s, asserted three times a lease),
// or with none (ROS 2's default) for a device topic.
inline eprosima::fastdds::dds::DataWriterQos writer_qos(eprosima::fastdds::dds::DataWriterQos q, const ConnectionQos& c,
                                                        double lease) {
  apply_common(q, c);
  if (c.lifespan) q.lifespan().duration = duration(*c.lifespan);
  q.liveliness().kind = eprosima::fastdds::dds::AUTOMATIC_LIVELINESS_QOS;
  if (!c.ros2_liveliness) {
    q.liveliness().lease_duration = duration(lease);
    q.liveliness().announcement_period = duration(lease / 3);
  }
  repaired_quickly(q);
  return q;
}

inline eprosima::fastdds::dds::DataReaderQos reader_qos(eprosima::fastdds::dds::DataReaderQos q, const ConnectionQos& c,
                                                        double lease) {
  apply_common(q, c);
  q.liveliness().kind = eprosima::fastdds::dds::AUTOMATIC_LIVELINESS_QOS;
  if (!c.ros2_liveliness) q.liveliness().lease_duration = duration(lease);
  return q;
}

}  // namespace comutar::dds
