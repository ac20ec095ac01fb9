#include "dds/recipient_filter.hpp"

#include <string>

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
  explicit RecipientFilter(std::string recipient) : recipient_(std::move(recipient)) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    return for_recipient(payload.data, payload.length, recipient_);
  }
  void set(std::string recipient) { recipient_ = std::move(recipient); }

 private:
  std::string recipient_;
};
#pragma GCC diagnostic pop

std::string unquoted(std::string s) {
  if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') s = s.substr(1, s.size() - 2);
  return s;
}

}  // namespace

bool for_recipient(const unsigned char* data, unsigned length, const std::string& recipient) {
  if (data == nullptr) return true;
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<unsigned char*>(data)), length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    std::string field;
    cdr >> field;  // the leading `recipient`
    return field.empty() || field == recipient;
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return true;
  }
}

ReturnCode RecipientFilterFactory::create_content_filter(const char* filter_class_name, const char*,
                                                         const fdds::TopicDataType*, const char*,
                                                         const ParameterSeq& filter_parameters,
                                                         fdds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::string(filter_class_name) != kRecipientFilterClass) {
    return ReturnCode::RETCODE_UNSUPPORTED;
  }
  if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) return ReturnCode::RETCODE_BAD_PARAMETER;
  std::string recipient = unquoted(filter_parameters[0]);
  if (filter_instance != nullptr) {  // new parameters for an existing filter
    static_cast<RecipientFilter*>(filter_instance)->set(std::move(recipient));
  } else {
    filter_instance = new RecipientFilter(std::move(recipient));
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
