// libFuzzer harness: the query language (core/include/comutar/query.hpp), as a query arrives
// from any participant on rt/comutar/queries. A query that parses prints as text that parses
// again to the same text.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "comutar/query.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto q = comutar::parse_query(text);
  if (!q) return 0;
  const std::string printed = q->to_string();
  auto again = comutar::parse_query(printed);
  if (!again || again->to_string() != printed) __builtin_trap();
  return 0;
}
