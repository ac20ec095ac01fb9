#pragma once
// Fast DDS 2.9.1's SecurityManager::discovered_participant(), called one at a time in a process
// (discovery_serializer.cpp says why: a data race fixed upstream in 2.9.2 and 2.10.0).
namespace comutar::dds {

// How many secured discoveries came through this library's definition since the process
// started: more than zero once a secured participant has discovered a peer, which shows that
// libfastrtps calls this library's definition and not its own.
unsigned long serialized_discoveries();

}  // namespace comutar::dds
