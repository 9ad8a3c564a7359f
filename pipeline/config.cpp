#include "pipeline/config.h"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <set>
#include <sstream>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"
#include "estimate/estimators/dr.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/rpgo.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

// Every options struct lists its fields once, in a Visit function; the same list reads them
// from YAML and writes the values in effect.
template <typename V>
void Visit(SimOptions& o, V& v) {
  v("robots", o.robots);
  v("steps", o.steps);
  v("dt", o.dt);
  v("path", o.path);
  v("speed", o.speed);
  v("radius", o.radius);
  v("spacing", o.spacing);
  v("climb", o.climb);
  v("amplitude", o.amplitude);
  v("period", o.period);
  v("path_seed", o.path_seed);
  v("range", o.range);
  v("drop_fraction", o.drop_fraction);
  v("neighbour_seed", o.neighbour_seed);
  v("both_directions", o.both_directions);
  v("type", o.type);
  v("rotation_noise", o.rotation_noise);
  v("odom_rot_sigma", o.odom_rot_sigma);
  v("meas_rot_sigma", o.meas_rot_sigma);
  v("odom_kappa", o.odom_kappa);
  v("meas_kappa", o.meas_kappa);
  v("odom_trans_sigma", o.odom_trans_sigma);
  v("meas_trans_sigma", o.meas_trans_sigma);
  v("distance_sigma", o.distance_sigma);
  v("initial_rot_sigma", o.initial_rot_sigma);
  v("initial_trans_sigma", o.initial_trans_sigma);
}

template <typename V>
void Visit(DeadReckoningOptions&, V&) {}

template <typename V>
void Visit(StudyOptions& o, V& v) {
  v("title", o.title);
  v("trials", o.trials);
  v("seed", o.seed);
  v("sweep", o.sweep);
  v("values", o.values);
  v("estimators", o.estimators);
  v("variants", o.variants);
  v("robot", o.robot);
  v("table_steps", o.table_steps);
  v("metrics", o.metrics);
  v("bootstrap", o.bootstrap);
}

template <typename V>
void Visit(RpgoOptions& o, V& v) {
  v("solver", o.solver);
  v("epsilon", o.epsilon);
  v("max_iterations", o.max_iterations);
  v("alpha", o.descent.alpha);
  v("beta", o.descent.beta);
  v("sigma", o.descent.sigma);
}

template <typename V>
void Visit(DrpgoOptions& o, V& v) {
  v("epsilon", o.descent.epsilon);
  v("max_iterations", o.descent.max_iterations);
  v("alpha", o.descent.alpha);
  v("beta", o.descent.beta);
  v("sigma", o.descent.sigma);
}

template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};

template <typename Names>
std::string JoinNames(const Names& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

long LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

// Reads the keys of one section into bound fields.
class FieldReader {
 public:
  FieldReader(const YAML::Node& section, fs::path file, std::string name)
      : section_(section), file_(std::move(file)), name_(std::move(name)) {
    if (section_ && !section_.IsNull() && !section_.IsMap()) {
      throw InputError(file_, LineOf(section_), "section '" + name_ + "' must be a map of key: value");
    }
  }

  template <typename T>
  void operator()(const char* key, T& field) {
    known_.push_back(key);
    if (!section_ || section_.IsNull()) return;
    const YAML::Node v = section_[key];
    if (!v) return;
    used_.insert(key);
    try {
      field = v.as<T>();
    } catch (const YAML::Exception&) {
      const char* what = IsVector<T>::value          ? "a list"
                         : std::is_same_v<T, bool> ? "true or false"
                         : std::is_integral_v<T> ? "a whole number"
                         : std::is_floating_point_v<T> ? "a number"
                                                       : "a string";
      throw InputError(file_, LineOf(v),
                       name_ + "." + key + ": expected " + what + ", got '" +
                           (v.IsScalar() ? v.Scalar() : std::string("a non-scalar")) + "'");
    }
  }

  // Rejects keys that no field consumed.
  void Finish() const {
    if (!section_ || section_.IsNull()) return;
    for (auto it = section_.begin(); it != section_.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (used_.count(key)) continue;
      throw InputError(file_, LineOf(it->first),
                       "unknown key '" + key + "' in section '" + name_ + "' (known: " +
                           (known_.empty() ? "none" : JoinNames(known_)) + ")");
    }
  }

 private:
  YAML::Node section_;
  fs::path file_;
  std::string name_;
  std::vector<std::string> known_;
  std::set<std::string> used_;
};

class FieldWriter {
 public:
  explicit FieldWriter(const std::string& name) { os_ << name << ":"; }
  template <typename T>
  void operator()(const char* key, const T& value) {
    any_ = true;
    os_ << "\n  " << key << ": ";
    if constexpr (IsVector<T>::value) {
      os_ << "[";
      for (std::size_t i = 0; i < value.size(); ++i) os_ << (i ? ", " : "") << value[i];
      os_ << "]";
    } else if constexpr (std::is_same_v<T, bool>) {
      os_ << (value ? "true" : "false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      // Plain when YAML allows it, else double-quoted.
      const bool plain = !value.empty() && value.find_first_of(":#{}[],&*!|>'\"%@`") == std::string::npos &&
                         value.front() != ' ' && value.back() != ' ';
      if (plain) {
        os_ << value;
      } else {
        os_ << '"';
        for (char c : value) os_ << (c == '"' || c == '\\' ? "\\" : "") << c;
        os_ << '"';
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      os_ << FormatDouble(value);
    } else {
      os_ << value;
    }
  }
  std::string str() { return os_.str() + (any_ ? "\n" : " {}\n"); }

 private:
  std::ostringstream os_;
  bool any_ = false;
};

YAML::Node LoadConfig(const fs::path& file) {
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
  std::set<std::string> sections = {"simulate", "study"};
  for (const auto& e : KnownEstimators()) sections.insert(e.name);
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (sections.count(key)) continue;
    throw InputError(file, LineOf(it->first),
                     "unknown section '" + key + "' (known: " + JoinNames(sections) + ")");
  }
  return root;
}

// Reads `Options` from section `name` of `config` (or defaults), validates, and describes it.
template <typename Options>
Options ReadOptions(const std::optional<fs::path>& config, const std::string& name,
                    const std::vector<std::pair<std::string, std::string>>& overrides = {}) {
  Options options;
  if (config) {
    YAML::Node root = LoadConfig(*config);
    // Overrides edit the loaded document in place, which keeps the other keys' line marks.
    YAML::Node section = root.IsNull() ? YAML::Node() : root[name];
    if (!overrides.empty() && !section.IsMap()) section = YAML::Node(YAML::NodeType::Map);
    for (const auto& [key, value] : overrides) section[key] = YAML::Load(value);
    FieldReader reader(section, *config, name);
    Visit(options, reader);
    reader.Finish();
    try {
      options.Validate();
    } catch (const UsageError& e) {
      throw InputError(*config, 0, e.what());
    }
  } else {
    options.Validate();
  }
  return options;
}

template <typename Options>
std::string Describe(Options options, const std::string& name) {
  FieldWriter w(name);
  Visit(options, w);
  return w.str();
}

template <typename Est, typename Options>
ConfiguredEstimator Make(const std::optional<fs::path>& config, const std::string& name) {
  const Options options = ReadOptions<Options>(config, name);
  return {std::make_unique<Est>(options), Describe(options, name)};
}

struct Factory {
  EstimatorInfo info;
  std::function<ConfiguredEstimator(const std::optional<fs::path>&)> make;
};

const std::vector<Factory>& Factories() {
  static const std::vector<Factory> factories = {
      {{"dr", "dead reckoning: compose initial.csv with the inter-time measurements"},
       [](const auto& config) { return Make<DeadReckoning, DeadReckoningOptions>(config, "dr"); }},
      {{"rpgo", "centralized RPGO: re-solve the whole graph G(k) at every step (Sec. 3, Alg. 1)"},
       [](const auto& config) { return Make<Rpgo, RpgoOptions>(config, "rpgo"); }},
      {{"drpgo", "distributed RPGO: each robot solves its local graph G_i(k) (Sec. 4)"},
       [](const auto& config) { return Make<Drpgo, DrpgoOptions>(config, "drpgo"); }},
  };
  return factories;
}

}  // namespace

const std::vector<EstimatorInfo>& KnownEstimators() {
  static const std::vector<EstimatorInfo> infos = [] {
    std::vector<EstimatorInfo> v;
    for (const auto& f : Factories()) v.push_back(f.info);
    return v;
  }();
  return infos;
}

ConfiguredEstimator MakeEstimator(const std::string& name, const std::optional<fs::path>& config) {
  for (const auto& f : Factories()) {
    if (f.info.name == name) return f.make(config);
  }
  std::vector<std::string> known;
  for (const auto& f : Factories()) known.push_back(f.info.name);
  throw UsageError("unknown estimator '" + name + "' (known: " + JoinNames(known) + ")");
}

SimOptions LoadSimulateOptions(const fs::path& config,
                               const std::vector<std::pair<std::string, std::string>>& overrides) {
  return ReadOptions<SimOptions>(config, "simulate", overrides);
}

void StudyOptions::Validate() const {
  auto fail = [](const std::string& what) { throw UsageError("study: " + what); };
  if (trials < 1) fail("trials must be >= 1");
  if (seed < 0) fail("seed must be >= 0");
  if (sweep.empty() != values.empty()) fail("sweep and values go together");
  if (estimators.empty()) fail("estimators must not be empty");
  if (variants.empty()) fail("variants must not be empty");
  if (robot < 1) fail("robot must be >= 1");
  if (bootstrap < 0) fail("bootstrap must be >= 0");
  for (const auto& m : metrics) {
    if (m != "bias" && m != "std" && m != "rms") fail("metrics must be bias, std or rms, not '" + m + "'");
  }
}

StudyOptions LoadStudyOptions(const fs::path& config) { return ReadOptions<StudyOptions>(config, "study"); }

std::string StudyOptionsYaml(const StudyOptions& options) { return Describe(options, "study"); }

std::string SimulateOptionsYaml(const SimOptions& options) {
  return Describe(options, "simulate");
}

}  // namespace mrloc
