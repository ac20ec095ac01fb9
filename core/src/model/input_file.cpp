#include "model/input_file.hpp"

#include <fstream>
#include <sstream>
#include <vector>

namespace comutar {
namespace {

namespace fs = std::filesystem;

std::string kind_of(fs::file_type t) {
  switch (t) {
    case fs::file_type::directory: return "a directory";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

// Where the parser is, as a JSON pointer: the SAX events of nlohmann::json, tracked only to name
// the place of an error the DOM parser reports without one.
class PathTracker {
 public:
  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(nlohmann::json::number_integer_t) { return value(); }
  bool number_unsigned(nlohmann::json::number_unsigned_t) { return value(); }
  bool number_float(nlohmann::json::number_float_t, const std::string&) { return value(); }
  bool string(std::string&) { return value(); }
  bool binary(nlohmann::json::binary_t&) { return value(); }
  bool start_object(std::size_t) { return open(false); }
  bool key(std::string& k) {
    levels_.back().key = k;
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(true); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t, const std::string& token, const nlohmann::json::exception& e) {
    token_ = token;
    failed_ = e.id;
    return false;
  }

  std::string pointer() const {
    std::string out;
    for (const Level& l : levels_) out += "/" + (l.array ? std::to_string(l.index) : l.key);
    return out.empty() ? "/" : out;
  }
  const std::string& token() const { return token_; }
  int failed() const { return failed_; }

 private:
  struct Level {
    bool array = false;
    std::size_t index = 0;
    std::string key;
  };
  bool value() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return true;
  }
  bool open(bool array) {
    levels_.push_back({array, 0, {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return value();
  }
  std::vector<Level> levels_;
  std::string token_;
  int failed_ = 0;
};

}  // namespace

Result<std::string> read_input_file(const fs::path& file, std::size_t limit) {
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || st.type() == fs::file_type::not_found) return Error(ErrorCode::kNotFound, "cannot open " + file.string());
  if (st.type() != fs::file_type::regular) {
    return Error(ErrorCode::kInvalidArgument, file.string() + " is " + kind_of(st.type()) + ", not a regular file");
  }
  const auto size = fs::file_size(file, ec);
  if (ec) return Error(ErrorCode::kInvalidArgument, "cannot read " + file.string() + ": " + ec.message());
  if (size > limit) {
    return Error(ErrorCode::kInvalidArgument, file.string() + " is " + std::to_string(size) + " bytes; an input file may have " +
                                                  std::to_string(limit) + " at most");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error(ErrorCode::kNotFound, "cannot open " + file.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error(ErrorCode::kInvalidArgument, "cannot read " + file.string());
  return ss.str();
}

Result<nlohmann::json> parse_json_input(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_discarded()) return j;
  PathTracker where;
  (void)nlohmann::json::sax_parse(text, &where);
  if (where.failed() == 406) {  // out_of_range.406: a number that overflows a double
    return Error(ErrorCode::kInvalidArgument,
                 where.pointer() + ": the number " + where.token() + " does not fit a double");
  }
  try {
    const nlohmann::json again = nlohmann::json::parse(text);  // for the parser's own message: where and what
    (void)again;
  } catch (const nlohmann::json::exception& e) {
    return Error(ErrorCode::kInvalidArgument, "/: malformed JSON: " + std::string(e.what()));
  }
  return Error(ErrorCode::kInvalidArgument, "/: malformed JSON");
}

}  // namespace comutar
