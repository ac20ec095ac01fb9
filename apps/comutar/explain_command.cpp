// `comutar query explain`: a query's demands and the QoS it implies.
#include "commands.hpp"

#include <iomanip>
#include <iostream>

#include "dataplane/connection_qos.hpp"

namespace comutar::cli {

int explain(const ExplainOptions& options) {
  auto q = parse_query(options.query);
  if (!q) {
    std::cerr << "error: " << q.error().message() << "\n";
    return 1;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  Status valid = q->validate(types);
  if (!valid.ok()) {
    std::cerr << "error: " << valid.message() << "\n";
    return 1;
  }
  const InformationType& type = *types.find(q->type);
  std::cout << "query      " << q->to_string() << "\n";
  std::cout << "type       " << type.name << " (" << type.idl_type << ", ~" << type.nominal_sample_bytes << " B/sample)\n";
  std::cout << "kind       " << (q->reactive() ? "reactive" : "deliberative") << ", "
            << (q->instantaneous() ? "instantaneous" : "time-extended") << "\n";
  std::cout << "φ_comm     " << q->bandwidth_mbps(type.nominal_sample_bytes) << " Mb/s\n";
  std::cout << "φ_pos      " << q->position_demand(options.sensor_range).describe() << " (sensor range "
            << options.sensor_range << " m)\n";
  std::cout << "reader QoS " << derive_reader_qos(*q, type, options.producer_rate_hz).describe() << "\n";
  return 0;
}

}  // namespace comutar::cli
