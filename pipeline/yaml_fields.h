// The YAML side of the options fields (estimate/common/fields.h): a FieldVisitor that reads a
// section of a config file into an options struct, and one that writes the values in effect.
// Internal to pipeline/: only config.cpp, run_config.cpp and yaml_fields.cpp include yaml-cpp.
// Errors are InputError "FILE:LINE: section.key: expected ..., got '...'".
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "estimate/common/fields.h"

namespace mrloc {

// The 1-based line of a node, 0 if unknown.
long LineOf(const YAML::Node& n);
// A map key's name; an InputError at its line when the key is a list or a map.
std::string KeyOf(const YAML::Node& key, const std::filesystem::path& file);

// Loads a config file whose top level is a map of sections; an unknown section is an
// InputError listing the known ones.
// `also`: accepts further section names (a labelled estimator configuration, registry.h).
YAML::Node LoadYamlFile(const std::filesystem::path& file, const std::set<std::string>& sections,
                        const std::function<bool(const std::string&)>& also = {});

// Reads the keys of one section into the fields visited.
class FieldReader final : public FieldVisitor {
 public:
  FieldReader(const YAML::Node& section, std::filesystem::path file, std::string name);

  void Field(const char* key, double& value) override;
  void Field(const char* key, int& value) override;
  void Field(const char* key, std::int64_t& value) override;
  void Field(const char* key, bool& value) override;
  void Field(const char* key, std::string& value) override;
  void Field(const char* key, std::vector<std::string>& value) override;
  void Field(const char* key, std::vector<int>& value) override;
  void Choice(const char* key, int* index, std::span<const std::string_view> names) override;

  // Rejects keys that no field consumed.
  void Finish() const;

 private:
  // Whether the key is present; if so, the field holds its value.
  template <typename T>
  bool Read(const char* key, T& field);

  YAML::Node section_;
  std::filesystem::path file_;
  std::string name_;
  std::vector<std::string> known_;
  std::set<std::string> used_;
};

// Writes "NAME:\n  key: value\n..." for the fields visited (" {}" when there are none).
class FieldWriter final : public FieldVisitor {
 public:
  explicit FieldWriter(const std::string& name) { os_ << name << ":"; }

  void Field(const char* key, double& value) override;
  void Field(const char* key, int& value) override { Key(key) << value; }
  void Field(const char* key, std::int64_t& value) override { Key(key) << value; }
  void Field(const char* key, bool& value) override { Key(key) << (value ? "true" : "false"); }
  void Field(const char* key, std::string& value) override;
  void Field(const char* key, std::vector<std::string>& value) override;
  void Field(const char* key, std::vector<int>& value) override;
  void Choice(const char* key, int* index, std::span<const std::string_view> names) override;

  std::string str() const { return os_.str() + (any_ ? "\n" : " {}\n"); }

 private:
  std::ostream& Key(const char* key);
  std::ostringstream os_;
  bool any_ = false;
};

// "a, b, c".
template <typename Names>
std::string JoinNames(const Names& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

}  // namespace mrloc
