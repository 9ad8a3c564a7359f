#include "pipeline/yaml_fields.h"

#include <cmath>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};

// A string YAML may hold plain, else double-quoted.
std::string YamlString(const std::string& value) {
  const bool plain = !value.empty() && value.find_first_of(":#{}[],&*!|>'\"%@`") == std::string::npos &&
                     value.front() != ' ' && value.back() != ' ';
  if (plain) return value;
  std::string s = "\"";
  for (char c : value) s += std::string(c == '"' || c == '\\' ? "\\" : "") + c;
  return s + "\"";
}

}  // namespace

long LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string KeyOf(const YAML::Node& key, const fs::path& file) {
  if (!key.IsScalar()) throw InputError(file, LineOf(key), "a key must be a plain name, not a list or a map");
  return key.Scalar();
}

YAML::Node LoadYamlFile(const fs::path& file, const std::set<std::string>& sections,
                        const std::function<bool(const std::string&)>& also) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file, 0, "config file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw InputError(file, e.mark.line + 1, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(file, 0, std::string("cannot read: ") + e.what());
  }
  if (root.IsNull()) return root;
  if (!root.IsMap()) throw InputError(file, LineOf(root), "a config file is a map of sections");
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = KeyOf(it->first, file);
    if (sections.count(key) || (also && also(key))) continue;
    throw InputError(file, LineOf(it->first), "unknown section '" + key + "' (known: " + JoinNames(sections) + ")");
  }
  return root;
}

FieldReader::FieldReader(const YAML::Node& section, fs::path file, std::string name)
    : section_(section), file_(std::move(file)), name_(std::move(name)) {
  if (section_ && !section_.IsNull() && !section_.IsMap())
    throw InputError(file_, LineOf(section_), "section '" + name_ + "' must be a map of key: value");
}

template <typename T>
bool FieldReader::Read(const char* key, T& field) {
  known_.push_back(key);
  if (!section_ || section_.IsNull()) return false;
  const YAML::Node v = section_[key];
  if (!v) return false;
  used_.insert(key);
  try {
    field = v.as<T>();
  } catch (const YAML::Exception&) {
    const char* what = IsVector<T>::value               ? "a list"
                       : std::is_same_v<T, bool>        ? "true or false"
                       : std::is_integral_v<T>          ? "a whole number"
                       : std::is_floating_point_v<T>    ? "a number"
                                                        : "a string";
    throw InputError(file_, LineOf(v),
                     name_ + "." + key + ": expected " + what + ", got '" +
                         (v.IsScalar() ? v.Scalar() : std::string("a non-scalar")) + "'");
  }
  return true;
}

void FieldReader::Field(const char* key, double& value) {
  if (Read(key, value) && !std::isfinite(value))
    throw InputError(file_, LineOf(section_[key]), name_ + "." + key + ": must be a finite number, not '" +
                                                       section_[key].Scalar() + "'");
}
void FieldReader::Field(const char* key, int& value) { Read(key, value); }
void FieldReader::Field(const char* key, std::int64_t& value) { Read(key, value); }
void FieldReader::Field(const char* key, bool& value) { Read(key, value); }
void FieldReader::Field(const char* key, std::string& value) { Read(key, value); }
void FieldReader::Field(const char* key, std::vector<std::string>& value) { Read(key, value); }
void FieldReader::Field(const char* key, std::vector<int>& value) { Read(key, value); }

void FieldReader::Choice(const char* key, int* index, std::span<const std::string_view> names) {
  std::string name(names[*index]);
  if (!Read(key, name)) return;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      *index = static_cast<int>(i);
      return;
    }
  }
  throw InputError(file_, LineOf(section_[key]),
                   name_ + "." + key + ": expected " + JoinChoices(names) + ", got '" + name + "'");
}

void FieldReader::Finish() const {
  if (!section_ || section_.IsNull()) return;
  for (auto it = section_.begin(); it != section_.end(); ++it) {
    const std::string key = KeyOf(it->first, file_);
    if (used_.count(key)) continue;
    throw InputError(file_, LineOf(it->first),
                     "unknown key '" + key + "' in section '" + name_ +
                         "' (known: " + (known_.empty() ? "none" : JoinNames(known_)) + ")");
  }
}

std::ostream& FieldWriter::Key(const char* key) {
  any_ = true;
  return os_ << "\n  " << key << ": ";
}

void FieldWriter::Field(const char* key, double& value) { Key(key) << FormatDouble(value); }
void FieldWriter::Field(const char* key, std::string& value) { Key(key) << YamlString(value); }
void FieldWriter::Field(const char* key, std::vector<std::string>& value) {
  Key(key) << "[";
  for (std::size_t i = 0; i < value.size(); ++i) os_ << (i ? ", " : "") << value[i];
  os_ << "]";
}
void FieldWriter::Field(const char* key, std::vector<int>& value) {
  Key(key) << "[";
  for (std::size_t i = 0; i < value.size(); ++i) os_ << (i ? ", " : "") << value[i];
  os_ << "]";
}
void FieldWriter::Choice(const char* key, int* index, std::span<const std::string_view> names) {
  Key(key) << names[*index];
}

}  // namespace mrloc
