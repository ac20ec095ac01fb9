#include "comutar/query.hpp"
#include "model/format.hpp"

#include <algorithm>
#include <cstring>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

namespace comutar {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

bool is_any(std::string_view s) { return lower(s) == "any" || s == "*"; }

// One comma-separated field of the query, with its column for error messages.
struct Field {
  std::string text;
  std::size_t column;  // 1-based
};

class QueryParser {
 public:
  explicit QueryParser(std::string_view text) : text_(text) {}

  Result<Query> parse() {
    COMUTAR_ASSIGN_OR_RETURN(auto fields, split());
    if (fields.size() != 7) {
      return fail(fields.empty() ? 1 : fields.back().column,
                  "expected 7 fields (type,id,time,position,rate,error,duration), found " +
                      std::to_string(fields.size()));
    }
    const auto& f = fields;
    Query q;
    COMUTAR_RETURN_IF_ERROR(type(f[0], q));
    COMUTAR_RETURN_IF_ERROR(ids(f[1], q));
    COMUTAR_RETURN_IF_ERROR(time(f[2], q));
    COMUTAR_RETURN_IF_ERROR(position(f[3], q));
    COMUTAR_RETURN_IF_ERROR(rate(f[4], q));
    COMUTAR_RETURN_IF_ERROR(error(f[5], q));
    COMUTAR_RETURN_IF_ERROR(duration(f[6], q));
    return q;
  }

 private:
  Error fail(std::size_t column, const std::string& what) const {
    return Error(ErrorCode::kInvalidArgument, "query, column " + std::to_string(column) + ": " + what + "\n  " +
                                                  std::string(text_) + "\n  " + std::string(column - 1, ' ') + "^");
  }

  // Splits on commas outside brackets and braces, trimming spaces.
  Result<std::vector<Field>> split() const {
    std::vector<Field> out;
    int depth = 0;
    std::size_t start = 0;
    auto push = [&](std::size_t end) {
      std::size_t b = start;
      while (b < end && std::isspace(static_cast<unsigned char>(text_[b]))) ++b;
      std::size_t e = end;
      while (e > b && std::isspace(static_cast<unsigned char>(text_[e - 1]))) --e;
      out.push_back({std::string(text_.substr(b, e - b)), b + 1});
    };
    if (text_.find_first_not_of(" \t") == std::string_view::npos) return fail(1, "empty query");
    for (std::size_t i = 0; i < text_.size(); ++i) {
      const char c = text_[i];
      if (c == '[' || c == '{') ++depth;
      if (c == ']' || c == '}') {
        if (--depth < 0) return fail(i + 1, std::string("unbalanced '") + c + "'");
      }
      if (c == ',' && depth == 0) {
        push(i);
        start = i + 1;
      }
    }
    if (depth != 0) return fail(text_.size(), "unclosed bracket");
    push(text_.size());
    for (const Field& f : out) {
      if (f.text.empty()) return fail(f.column, "empty field");
    }
    return out;
  }

  // A number with an optional unit from `units` (name -> factor); a bare number uses factor 1.
  Result<double> quantity(const std::string& s, std::size_t column,
                          const std::vector<std::pair<std::string, double>>& units, const char* what) const {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      return fail(column, std::string("expected ") + what + ", got '" + s + "'");
    }
    const std::string unit = lower(s.substr(used));
    double factor = unit.empty() ? 1.0 : 0.0;
    for (const auto& [name, f] : units) {
      if (unit == name) factor = f;
    }
    // Found by fuzz_query: 10^26 s, inf or nan parsed, and printed back as something else.
    constexpr double kMaxQuantity = 1e9;  // 31 years, a million km, a GHz
    if (factor != 0.0 && (!std::isfinite(v * factor) || std::abs(v * factor) > kMaxQuantity)) {
      return fail(column, std::string(what) + " '" + s + "' is out of range (at most 1e9 in magnitude)");
    }
    if (factor != 0.0) return v * factor;
    std::string known;
    for (const auto& [name, f] : units) known += (known.empty() ? "" : ", ") + name;
    return fail(column + used, "unknown unit '" + s.substr(used) + "' (expected " + known + ")");
  }

  static const std::vector<std::pair<std::string, double>>& time_units() {
    static const std::vector<std::pair<std::string, double>> u{{"s", 1.0}, {"ms", 1e-3}, {"min", 60.0}, {"h", 3600.0}};
    return u;
  }
  static const std::vector<std::pair<std::string, double>>& length_units() {
    static const std::vector<std::pair<std::string, double>> u{{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}};
    return u;
  }

  Status type(const Field& f, Query& q) const {
    for (std::size_t i = 0; i < f.text.size(); ++i) {
      const char c = f.text[i];
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
        return fail(f.column + i, "an information type is letters, digits, '-' and '_'");
      }
    }
    q.type = lower(f.text);
    std::replace(q.type.begin(), q.type.end(), '_', '-');
    return {};
  }

  Status ids(const Field& f, Query& q) const {
    if (is_any(f.text)) return {};
    std::string body = f.text;
    std::size_t col = f.column;
    if (body.front() == '{') {
      if (body.back() != '}') return fail(f.column + body.size() - 1, "expected '}'");
      body = body.substr(1, body.size() - 2);
      ++col;
    }
    if (!body.empty() && body.back() == ';') return fail(col + body.size() - 1, "empty id after ';'");
    std::stringstream ss(body);
    std::string id;
    while (std::getline(ss, id, ';')) {
      id.erase(0, id.find_first_not_of(' '));
      id.erase(id.find_last_not_of(' ') + 1);
      if (id.empty()) return fail(col, "empty id");
      // Found by fuzz_query: {AnY;x} and {{x}} parsed, and printed back as another query.
      if (is_any(id)) return fail(col, "'" + id + "' is the keyword ANY, not an id: write ANY alone");
      const bool bad = std::any_of(id.begin(), id.end(), [](unsigned char c) {
        return c < 0x20 || c == 0x7f || std::strchr("{};[]", c) != nullptr;
      });
      if (bad) return fail(col, "id '" + id + "' has a character an id may not have ({ } ; [ ] or a control character)");
      q.ids.push_back(id);
    }
    if (q.ids.empty()) return fail(col, "expected an id, {id;id} or ANY");
    return {};
  }

  // [a:b] -> (first, second) as field texts with columns.
  Result<std::pair<Field, Field>> range(const std::string& s, std::size_t column, const char* what) const {
    if (s.size() < 2 || s.front() != '[' || s.back() != ']') {
      return fail(column, std::string("expected ") + what + " like [a:b] or ANY");
    }
    const std::string body = s.substr(1, s.size() - 2);
    const auto colon = body.find(':');
    if (colon == std::string::npos) return fail(column + 1, "expected ':' between the two bounds");
    auto trim = [](std::string t) {
      t.erase(0, t.find_first_not_of(' '));
      t.erase(t.find_last_not_of(' ') + 1);
      return t;
    };
    return std::make_pair(Field{trim(body.substr(0, colon)), column + 1}, Field{trim(body.substr(colon + 1)), column + colon + 2});
  }

  Status time(const Field& f, Query& q) const {
    if (is_any(f.text)) return {};
    COMUTAR_ASSIGN_OR_RETURN(auto r, range(f.text, f.column, "a time window"));
    COMUTAR_ASSIGN_OR_RETURN(auto a, quantity(r.first.text, r.first.column, time_units(), "a time such as 0 or -1s"));
    COMUTAR_ASSIGN_OR_RETURN(auto b, quantity(r.second.text, r.second.column, time_units(), "a time such as -1s"));
    // The paper writes the newest bound first: [0:-1s] is from now back to one second ago.
    if (a < b) {
      return fail(r.first.column, "time window [" + r.first.text + ":" + r.second.text +
                                       "] ends before it starts: write [newest:oldest], e.g. [0:-1s]");
    }
    q.time = TimeWindow{a, b};
    return {};
  }

  Status position(const Field& f, Query& q) const {
    if (is_any(f.text)) return {};
    if (f.text.size() < 2 || f.text.front() != '[' || f.text.back() != ']') {
      return fail(f.column, "expected a region like [x0:x1,y0:y1] or ANY");
    }
    const std::string body = f.text.substr(1, f.text.size() - 2);
    const auto comma = body.find(',');
    if (comma == std::string::npos) return fail(f.column + 1, "expected [x0:x1,y0:y1]");
    COMUTAR_ASSIGN_OR_RETURN(auto xs, range("[" + body.substr(0, comma) + "]", f.column, "an x range"));
    COMUTAR_ASSIGN_OR_RETURN(auto ys, range("[" + body.substr(comma + 1) + "]", f.column + comma + 1, "a y range"));
    COMUTAR_ASSIGN_OR_RETURN(auto x0, quantity(xs.first.text, xs.first.column, length_units(), "a length"));
    COMUTAR_ASSIGN_OR_RETURN(auto x1, quantity(xs.second.text, xs.second.column, length_units(), "a length"));
    COMUTAR_ASSIGN_OR_RETURN(auto y0, quantity(ys.first.text, ys.first.column, length_units(), "a length"));
    COMUTAR_ASSIGN_OR_RETURN(auto y1, quantity(ys.second.text, ys.second.column, length_units(), "a length"));
    q.position = Aabb{x0, x1, y0, y1};
    return {};
  }

  Status rate(const Field& f, Query& q) const {
    if (is_any(f.text)) return {};
    COMUTAR_ASSIGN_OR_RETURN(q.rate_hz, quantity(f.text, f.column, {{"hz", 1.0}, {"khz", 1e3}}, "a rate such as 15Hz"));
    return {};
  }

  Status error(const Field& f, Query& q) const {
    if (is_any(f.text)) return {};
    COMUTAR_ASSIGN_OR_RETURN(q.error, quantity(f.text, f.column, length_units(), "an error such as 1cm"));
    return {};
  }

  Status duration(const Field& f, Query& q) const {
    if (lower(f.text) == "once") return {};
    COMUTAR_ASSIGN_OR_RETURN(q.duration, quantity(f.text, f.column, time_units(), "a duration such as 20s, 1min or ONCE"));
    return {};
  }

  std::string_view text_;
};

// The shortest text that reads back as the same double: a query travels as text (QueryRequest),
// and six digits turned a window of 1066676 s into one of 17778 min (found by fuzz_query).
std::string exact(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : format_number(v);
}

// Whole centimetres print as such. A length within 1e-9 cm of none but 0 (2e-37 m) is not 0 cm:
// "0cm" read back as 0, which prints as "0" (found by fuzz_query), so it keeps its metres.
std::string length(double metres) {
  if (metres == 0.0) return "0";
  const double cm = metres * 100.0, whole = std::round(cm);
  if (whole != 0.0 && std::abs(metres) < 1.0 && std::abs(cm - whole) < 1e-9) return exact(whole) + "cm";
  return exact(metres) + "m";
}

std::string seconds(double s) {
  if (s != 0.0 && std::abs(s) >= 60.0 && std::fmod(std::abs(s), 60.0) == 0.0) return exact(s / 60.0) + "min";
  if (s == 0.0) return "0";
  return exact(s) + "s";
}

}  // namespace

Result<Query> parse_query(std::string_view text) { return QueryParser(text).parse(); }

double Query::bandwidth_mbps(std::size_t sample_bytes) const {
  if (!rate_hz) return 0.0;
  return *rate_hz * static_cast<double>(sample_bytes) * 8.0 / 1e6;
}

Region Query::position_demand(double sensor_range) const {
  if (!position) return Region::everywhere();
  return Region::box(position->x0 - sensor_range, position->x1 + sensor_range, position->y0 - sensor_range,
                     position->y1 + sensor_range);
}

std::string Query::to_string() const {
  std::string s;
  std::string t = type;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return c == '-' ? '_' : std::toupper(c); });
  s += t + ",";
  if (ids.empty()) {
    s += "ANY";
  } else if (ids.size() == 1) {
    s += ids[0];
  } else {
    s += "{";
    for (std::size_t i = 0; i < ids.size(); ++i) s += (i ? ";" : "") + ids[i];
    s += "}";
  }
  s += ",";
  s += time ? "[" + seconds(time->newest) + ":" + seconds(time->oldest) + "]" : "ANY";
  s += ",";
  s += position ? "[" + length(position->x0) + ":" + length(position->x1) + "," + length(position->y0) + ":" +
                      length(position->y1) + "]"
                : "ANY";
  s += ",";
  s += rate_hz ? exact(*rate_hz) + "Hz" : "ANY";
  s += ",";
  s += error ? length(*error) : "ANY";
  s += ",";
  s += duration == 0.0 ? "ONCE" : seconds(duration);
  return s;
}

Status Query::validate(const InformationTypeRegistry& types) const {
  if (!types.contains(type)) {
    std::string known;
    for (const auto& n : types.names()) known += (known.empty() ? "" : ", ") + n;
    return Error(ErrorCode::kNotFound, "query for unknown information type '" + type + "' (known: " + known + ")");
  }
  if (rate_hz && !(std::isfinite(*rate_hz) && *rate_hz > 0.0)) {
    return Error(ErrorCode::kInvalidArgument, "rate " + format_number(*rate_hz) + " Hz must be positive");
  }
  if (time) {
    if (!std::isfinite(time->newest) || !std::isfinite(time->oldest)) {
      return Error(ErrorCode::kInvalidArgument, "time window bounds must be finite");
    }
    if (time->newest > 0.0) {
      return Error(ErrorCode::kInvalidArgument, "time window [" + format_number(time->newest) + "s:" + format_number(time->oldest) +
                                                    "s] ends in the future; offsets are 0 (now) or negative (past)");
    }
  }
  if (position) {
    const Aabb& b = *position;
    if (!(std::isfinite(b.x0) && std::isfinite(b.x1) && std::isfinite(b.y0) && std::isfinite(b.y1))) {
      return Error(ErrorCode::kInvalidArgument, "region bounds must be finite");
    }
    if (b.x1 < b.x0 || b.y1 < b.y0) {
      return Error(ErrorCode::kInvalidArgument, "region [" + format_number(b.x0) + ":" + format_number(b.x1) + "," + format_number(b.y0) + ":" +
                                                    format_number(b.y1) + "] ends before it starts");
    }
  }
  if (error && !(std::isfinite(*error) && *error >= 0.0)) {
    return Error(ErrorCode::kInvalidArgument, "error " + format_number(*error) + " m must not be negative");
  }
  if (!(std::isfinite(duration) && duration >= 0.0)) {
    return Error(ErrorCode::kInvalidArgument, "duration " + format_number(duration) + " s must not be negative");
  }
  return {};
}

}  // namespace comutar
