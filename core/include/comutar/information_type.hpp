// Information types F (paper §III-A): the shared vocabulary of action inputs and outputs.
// Each name binds to an IDL type in idl/ and to a plain C++ struct that actions exchange in process.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "comutar/result.hpp"

namespace comutar {

// A port whose type is "*" accepts or produces any information type (export/import data).
inline constexpr std::string_view kAnyType = "*";

struct InformationType {
  std::string name;         // e.g. "range-data"
  std::string description;
  std::string idl_type;     // DDS type name, e.g. "comutar::msg::dds_::RangeData_"
  std::size_t nominal_sample_bytes = 0;  // serialized size of a typical sample, for bandwidth demands
  // Fields of the IDL type that content filters may use for a query's id and position; empty
  // when the type has none (then the filtering happens in the sensor database instead).
  std::string id_field{};
  std::string x_field{};
  std::string y_field{};
};

class InformationTypeRegistry {
 public:
  // A registry holding the framework's built-in types (range-data, robot-pose, box-pose, obstacles).
  static InformationTypeRegistry with_builtins();

  Status add(InformationType type);
  const InformationType* find(std::string_view name) const;
  bool contains(std::string_view name) const { return find(name) != nullptr; }
  std::vector<std::string> names() const;

 private:
  std::map<std::string, InformationType, std::less<>> types_;
};

// Maps a C++ sample struct to its information type name; specialise with COMUTAR_INFORMATION_TYPE.
template <class T>
struct InformationTypeOf;

#define COMUTAR_INFORMATION_TYPE(CppType, Name)                   \
  template <>                                                     \
  struct comutar::InformationTypeOf<CppType> {                    \
    static constexpr std::string_view name = Name;                \
  }

// One sample of some information type, shared immutably between producer and consumers.
class Sample {
 public:
  Sample() = default;
  template <class T>
  static Sample of(T value, double stamp) {
    Sample s;
    s.type_ = std::string(InformationTypeOf<T>::name);
    s.stamp_ = stamp;
    s.data_ = std::make_shared<const T>(std::move(value));
    return s;
  }
  const std::string& type() const noexcept { return type_; }
  double stamp() const noexcept { return stamp_; }
  bool empty() const noexcept { return data_ == nullptr; }
  // The payload, or nullptr when the sample holds another type.
  template <class T>
  const T* get() const noexcept {
    if (data_ == nullptr || type_ != InformationTypeOf<T>::name) return nullptr;
    return static_cast<const T*>(data_.get());
  }

 private:
  std::string type_;
  double stamp_ = 0.0;
  std::shared_ptr<const void> data_;
};

}  // namespace comutar
