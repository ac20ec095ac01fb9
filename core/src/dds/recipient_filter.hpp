// The content filter of the auction's addressed topics (bids, start reports, offers, releases):
// a robot's reader takes what is for everyone (an empty `recipient`) or for it. Fast DDS's
// built-in SQL filter deserializes every sample into a DynamicData once per filtering reader,
// which costs milliseconds for a joint round's answers; this one reads the leading string of the
// CDR payload, which every addressed type (idl/comutar/msg/Auction.idl) begins with. The filter expression
// is the SQL it stands for, so that DDS tools show what it does.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace comutar::dds {

// The filter class name readers ask for; every comutar participant registers the factory, so
// that writers filter for their readers (writer-side filtering).
inline constexpr const char* kRecipientFilterClass = "COMUTAR_RECIPIENT";
inline constexpr const char* kRecipientFilterExpression = "recipient = '' OR recipient = %0";
// A participant hosting robots (DataPlane::host) takes what is for any of them: its parameter is
// the pattern recipients_pattern() writes, which the filter reads back as a set of names (no
// regular expression runs per sample).
inline constexpr const char* kRecipientSetFilterExpression = "recipient = '' OR recipient MATCH %0";

// What a participant's readers of the addressed topics take besides what is for everyone.
struct RecipientSelection {
  std::string one;       // what is for this id (a robot's own participant)
  bool hosting = false;  // what is for one of the robots it hosts (the set given later)
  bool any() const { return hosting || !one.empty(); }
};

// "'^(r1|r2)$'": the MATCH parameter for these names (characters other than letters, digits
// and '_' escaped); with none, it matches only the empty recipient.
std::string recipients_pattern(const std::vector<std::string>& names);
// The names of a recipients_pattern() (quoted or not); nullopt when it is not one.
std::optional<std::set<std::string>> recipients_of_pattern(std::string pattern);

// Filters samples of a type whose first member is the `recipient` string (msg::BidReply,
// msg::StartReport, msg::OfferReply, msg::OfferRelease). Its one parameter is the recipient,
// quoted or not.
// Fast DDS's filter interfaces have no virtual destructor; instances are deleted as their own type.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class RecipientFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};
#pragma GCC diagnostic pop

// The factory every participant of this process registers (it outlives them all).
RecipientFilterFactory& recipient_filters();

// Whether a serialized sample is for `recipient` (exposed for tests), or for one of `recipients`:
// true for anything that cannot be read, so that a malformed sample is never silently lost by
// the filter.
bool for_recipient(const unsigned char* data, unsigned length, const std::string& recipient);
bool for_recipients(const unsigned char* data, unsigned length, const std::set<std::string>& recipients);

}  // namespace comutar::dds
