#include "dds/recipient_filter.hpp"

#include <cctype>
#include <mutex>
#include <string>
#include <utility>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

namespace comutar::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class RecipientFilter final : public fdds::IContentFilter {
 public:
  RecipientFilter(std::set<std::string> recipients, bool hosting) : hosting_(hosting), recipients_(std::move(recipients)) {}
  bool hosting() const { return hosting_; }  // a set's MATCH pattern, not one name
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    std::lock_guard<std::mutex> lock(mutex_);  // new parameters may come while a writer filters
    return for_recipients(payload.data, payload.length, recipients_);
  }
  void set(std::set<std::string> recipients) {
    std::lock_guard<std::mutex> lock(mutex_);
    recipients_ = std::move(recipients);
  }

 private:
  const bool hosting_;
  mutable std::mutex mutex_;
  std::set<std::string> recipients_;
};
#pragma GCC diagnostic pop

std::string unquoted(std::string s) {
  if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') s = s.substr(1, s.size() - 2);
  return s;
}

}  // namespace

bool for_recipient(const unsigned char* data, unsigned length, const std::string& recipient) {
  return for_recipients(data, length, {recipient});
}

bool for_recipients(const unsigned char* data, unsigned length, const std::set<std::string>& recipients) {
  if (data == nullptr) return true;
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<unsigned char*>(data)), length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    std::string field;
    cdr >> field;  // the leading `recipient`
    return field.empty() || recipients.count(field) != 0;
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return true;
  }
}

std::string recipients_pattern(const std::vector<std::string>& names) {
  std::string p = "'^(";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) p += '|';
    for (char c : names[i]) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') p += '\\';
      p += c;
    }
  }
  return p + ")$'";
}

std::optional<std::set<std::string>> recipients_of_pattern(std::string pattern) {
  pattern = unquoted(std::move(pattern));
  if (pattern.size() < 4 || pattern.rfind("^(", 0) != 0 || pattern.compare(pattern.size() - 2, 2, ")$") != 0) {
    return std::nullopt;
  }
  std::set<std::string> names;
  std::string name;
  bool any = false;
  for (std::size_t i = 2; i + 2 < pattern.size(); ++i) {
    const char c = pattern[i];
    if (c == '\\' && i + 3 < pattern.size()) {
      name += pattern[++i];
    } else if (c == '|') {
      names.insert(std::exchange(name, {}));
    } else {
      name += c;
    }
    any = true;
  }
  if (any) names.insert(name);
  return names;
}

ReturnCode RecipientFilterFactory::create_content_filter(const char* filter_class_name, const char*,
                                                         const fdds::TopicDataType*, const char* filter_expression,
                                                         const ParameterSeq& filter_parameters,
                                                         fdds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::string(filter_class_name) != kRecipientFilterClass) {
    return ReturnCode::RETCODE_UNSUPPORTED;
  }
  if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) return ReturnCode::RETCODE_BAD_PARAMETER;
  auto* existing = static_cast<RecipientFilter*>(filter_instance);
  // New parameters for an existing filter come without an expression: it keeps its own.
  const bool hosting = filter_expression != nullptr ? std::string(filter_expression) == kRecipientSetFilterExpression
                                                    : existing != nullptr && existing->hosting();
  std::set<std::string> recipients;
  if (hosting) {
    auto names = recipients_of_pattern(filter_parameters[0]);
    if (!names) return ReturnCode::RETCODE_BAD_PARAMETER;
    recipients = std::move(*names);
  } else {
    recipients.insert(unquoted(filter_parameters[0]));
  }
  if (existing != nullptr && existing->hosting() == hosting) {  // new parameters for an existing filter
    existing->set(std::move(recipients));
  } else if (existing != nullptr) {
    return ReturnCode::RETCODE_BAD_PARAMETER;  // a filter of one name cannot become one of a set
  } else {
    filter_instance = new RecipientFilter(std::move(recipients), hosting);
  }
  return ReturnCode::RETCODE_OK;
}

ReturnCode RecipientFilterFactory::delete_content_filter(const char* filter_class_name,
                                                         fdds::IContentFilter* filter_instance) {
  if (filter_class_name == nullptr || std::string(filter_class_name) != kRecipientFilterClass) {
    return ReturnCode::RETCODE_UNSUPPORTED;
  }
  delete static_cast<RecipientFilter*>(filter_instance);
  return ReturnCode::RETCODE_OK;
}

RecipientFilterFactory& recipient_filters() {
  static RecipientFilterFactory factory;
  return factory;
}

}  // namespace comutar::dds
