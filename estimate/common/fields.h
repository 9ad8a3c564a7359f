// Options fields, declared once beside each options struct and walked by whatever reads or writes
// them (pipeline/config_fields.cpp reads YAML and writes the values in effect). estimate/ knows
// no file format: a struct lists its fields in `void VisitFields(FieldVisitor& v)`, as
//
//   void VisitFields(FieldVisitor& v) {
//     v("epsilon", epsilon);
//     v("solver", solver);  // an enum with a name table (EnumNames below)
//   }
//
// String-valued choices are enums whose names live in one table: declare
// `std::span<const std::string_view> EnumNames(E)` beside the enum (found by argument-dependent
// lookup), with the names in the order of the enum's values 0, 1, ...
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mrloc {

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;

  virtual void Field(const char* key, double& value) = 0;
  virtual void Field(const char* key, int& value) = 0;
  virtual void Field(const char* key, std::int64_t& value) = 0;
  virtual void Field(const char* key, bool& value) = 0;
  virtual void Field(const char* key, std::string& value) = 0;
  virtual void Field(const char* key, std::vector<std::string>& value) = 0;
  virtual void Field(const char* key, std::vector<int>& value) = 0;
  // An enum field: *index is the value's position in `names`.
  virtual void Choice(const char* key, int* index, std::span<const std::string_view> names) = 0;

  // Called for every field before it is read or written (default: nothing). A test uses it to
  // check that the fields visited cover the whole struct (tests/pipeline/test_config.cpp).
  virtual void Visited(const char* key, const void* field, std::size_t size) {
    (void)key, (void)field, (void)size;
  }

  template <typename T>
  void operator()(const char* key, T& value) {
    Visited(key, &value, sizeof(T));
    if constexpr (std::is_enum_v<T>) {
      int index = static_cast<int>(value);
      Choice(key, &index, EnumNames(value));
      value = static_cast<T>(index);
    } else {
      Field(key, value);
    }
  }
};

// The name of an enum value, from its table.
template <typename E>
  requires std::is_enum_v<E>
std::string_view NameOf(E value) {
  const auto names = EnumNames(value);
  const auto i = static_cast<std::size_t>(value);
  return i < names.size() ? names[i] : std::string_view("unknown");
}

// The enum value named `name`, or nullopt.
template <typename E>
  requires std::is_enum_v<E>
std::optional<E> ParseEnum(std::string_view name) {
  const auto names = EnumNames(E{});
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<E>(i);
  return std::nullopt;
}

// "a, b or c" from a name table (for messages).
std::string JoinChoices(std::span<const std::string_view> names);

}  // namespace mrloc
