#include "pipeline/config.h"
#include "pipeline/run.h"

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

// Algorithm 1 on a robot's local graph (drpgo; dr with landmarks).
template <typename V>
void VisitDescent(GradientDescentOptions& o, V& v) {
  v("epsilon", o.epsilon);
  v("max_iterations", o.max_iterations);
  v("alpha", o.alpha);
  v("beta", o.beta);
  v("sigma", o.sigma);
}

template <typename V>
void Visit(DeadReckoningOptions& o, V& v) {
  VisitDescent(o.descent, v);
  v("landmark_gate", o.landmark_gate);
}

template <typename V>
void Visit(RecordedRunOptions& o, V& v) {
  v("robots", o.robots);
  v("duration", o.duration);
  v("dt", o.dt);
  v("speed", o.speed);
  v("spacing", o.spacing);
  v("yaw_rate_sigma", o.yaw_rate_sigma);
  v("speed_jitter", o.speed_jitter);
  v("wheel_radius", o.wheel_radius);
  v("track_width", o.track_width);
  v("ticks_per_rev", o.ticks_per_rev);
  v("radius_error", o.radius_error);
  v("slip_k", o.slip_k);
  v("encoder_rate", o.encoder_rate);
  v("camera_width", o.camera_width);
  v("camera_height", o.camera_height);
  v("camera_f", o.camera_f);
  v("drop_fraction", o.drop_fraction);
  v("overhead_width", o.overhead_width);
  v("overhead_height", o.overhead_height);
  v("overhead_f", o.overhead_f);
  v("overhead_height_m", o.overhead_height_m);
  v("overhead_every", o.overhead_every);
  v("image_noise", o.image_noise);
  v("image_blur", o.image_blur);
  v("image_format", o.image_format);
  v("jpeg_quality", o.jpeg_quality);
  v("tag_size", o.tag_size);
  v("top_tag_size", o.top_tag_size);
}

// run.yaml's sections.
template <typename V>
void VisitRun(RunConfig& o, V& v) {
  v("name", o.name);
  v("dt", o.dt);
  v("t0", o.t0);
  v("steps", o.steps);
  v("tolerance", o.tolerance);
  v("targets", o.targets);
  v("relative", o.relative);
  v("landmarks", o.landmarks);
  v("landmark_relative", o.landmark_relative);
}
template <typename V>
void VisitTruth(RunConfig& o, V& v) {
  v("source", o.truth_source);
  v("camera", o.truth_camera);
  v("pose", o.truth_pose);
  v("images", o.truth_images);
  v("file", o.truth_file);
  v("body_z", o.body_z);
}
template <typename V>
void Visit(RunRobotConfig& o, V& v) {
  v("id", o.id);
  v("camera", o.camera);
  v("images", o.images);
  v("odometry", o.odometry);
  v("odometry_type", o.odometry_type);
  v("wheel_radius", o.wheel.wheel_radius);
  v("track_width", o.wheel.track_width);
  v("ticks_per_rev", o.wheel.ticks_per_rev);
  v("k_wheel", o.wheel.k_wheel);
  v("k_yaw", o.wheel.k_yaw);
  v("k_yaw_per_m", o.wheel.k_yaw_per_m);
  v("max_gap", o.wheel.max_gap);
  v("gyro", o.gyro);
  v("gyro_sigma", o.gyro_sigma);
  v("visual_odometry", o.visual_odometry);
}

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
  v("landmark_gate", o.landmark_gate);
}

template <typename V>
void Visit(DrpgoOptions& o, V& v) {
  VisitDescent(o.descent, v);
  v("landmark_gate", o.landmark_gate);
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

YAML::Node LoadYamlFile(const fs::path& file, const std::set<std::string>& sections) {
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
    const std::string key = it->first.as<std::string>();
    if (sections.count(key)) continue;
    throw InputError(file, LineOf(it->first),
                     "unknown section '" + key + "' (known: " + JoinNames(sections) + ")");
  }
  return root;
}

YAML::Node LoadConfig(const fs::path& file) {
  std::set<std::string> sections = {"simulate", "study", "recorded_run"};
  for (const auto& e : KnownEstimators()) sections.insert(e.name);
  return LoadYamlFile(file, sections);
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

RecordedRunOptions LoadRecordedRunOptions(const fs::path& config) {
  return ReadOptions<RecordedRunOptions>(config, "recorded_run");
}

std::string RecordedRunOptionsYaml(const RecordedRunOptions& options) { return Describe(options, "recorded_run"); }

bool ConfigHasSection(const fs::path& config, const std::string& name) {
  const YAML::Node root = LoadConfig(config);
  return root.IsMap() && root[name];
}

RunConfig LoadRunConfig(const fs::path& run_dir) {
  const fs::path file = run_dir / "run.yaml";
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw InputError(run_dir, 0, "not a run directory");
  if (!fs::exists(file, ec)) throw InputError(file, 0, "missing: a run directory holds run.yaml (docs/run-format.md)");
  const YAML::Node root = LoadYamlFile(file, {"run", "ground_truth", "robots"});
  RunConfig run;
  run.dir = run_dir;
  run.name = run_dir.filename().string();
  {
    FieldReader r(root["run"], file, "run");
    VisitRun(run, r);
    r.Finish();
  }
  {
    FieldReader r(root["ground_truth"], file, "ground_truth");
    VisitTruth(run, r);
    r.Finish();
  }
  const YAML::Node robots = root["robots"];
  if (!robots || !robots.IsSequence() || robots.size() == 0)
    throw InputError(file, robots ? LineOf(robots) : 0, "robots: expected a list of robots (id, odometry, ...)");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    RunRobotConfig rc;
    FieldReader r(robots[i], file, "robots[" + std::to_string(i) + "]");
    Visit(rc, r);
    r.Finish();
    const long line = LineOf(robots[i]);
    if (rc.id < 1) throw InputError(file, line, "robots[" + std::to_string(i) + "].id must be >= 1");
    for (const auto& other : run.robots)
      if (other.id == rc.id) throw InputError(file, line, "robot " + std::to_string(rc.id) + " is listed twice");
    if (rc.odometry.empty()) throw InputError(file, line, "robot " + std::to_string(rc.id) + ": odometry is required");
    if (rc.odometry_type != "ticks" && rc.odometry_type != "velocity")
      throw InputError(file, line, "robot " + std::to_string(rc.id) + ": odometry_type must be ticks or velocity");
    if (rc.images.empty() != rc.camera.empty())
      throw InputError(file, line, "robot " + std::to_string(rc.id) + ": images and camera go together");
    try {
      rc.wheel.Validate();
    } catch (const UsageError& e) {
      throw InputError(file, line, "robot " + std::to_string(rc.id) + ": " + e.what());
    }
    if (!(rc.gyro_sigma > 0)) throw InputError(file, line, "robot " + std::to_string(rc.id) + ": gyro_sigma must be > 0");
    run.robots.push_back(rc);
  }
  if (!(run.dt > 0)) throw InputError(file, 0, "run.dt must be > 0");
  if (run.steps < 0) throw InputError(file, 0, "run.steps must be >= 0");
  if (run.truth_source != "overhead" && run.truth_source != "file")
    throw InputError(file, 0, "ground_truth.source must be overhead or file");
  // Every referenced file must exist: a missing stream is a clear error, never a silent drop.
  auto need = [&](const std::string& key, const std::string& rel) {
    if (rel.empty()) return;
    if (!fs::exists(run.Path(rel), ec)) throw InputError(file, 0, key + ": " + run.Path(rel).string() + " not found");
  };
  bool any_images = false;
  for (const auto& rc : run.robots) {
    const std::string who = "robot " + std::to_string(rc.id);
    need(who + " odometry", rc.odometry);
    need(who + " camera", rc.camera);
    need(who + " images", rc.images);
    need(who + " gyro", rc.gyro);
    need(who + " visual_odometry", rc.visual_odometry);
    any_images |= !rc.images.empty();
  }
  if (run.truth_source == "overhead") {
    if (run.truth_camera.empty() || run.truth_pose.empty() || run.truth_images.empty())
      throw InputError(file, 0, "ground_truth: source overhead needs camera, pose and images");
    need("ground_truth.camera", run.truth_camera);
    need("ground_truth.pose", run.truth_pose);
    need("ground_truth.images", run.truth_images);
    any_images = true;
  } else {
    if (run.truth_file.empty()) throw InputError(file, 0, "ground_truth: source file needs file");
    need("ground_truth.file", run.truth_file);
  }
  if (any_images && run.targets.empty()) throw InputError(file, 0, "run.targets (the target map) is needed with images");
  need("run.targets", run.targets);
  need("run.relative", run.relative);
  need("run.landmarks", run.landmarks);
  need("run.landmark_relative", run.landmark_relative);
  if (!run.landmark_relative.empty() && run.landmarks.empty())
    throw InputError(file, 0, "run.landmark_relative needs run.landmarks (the landmark map)");
  return run;
}

std::string RunConfigYaml(const RunConfig& run) {
  RunConfig copy = run;
  std::string out;
  {
    FieldWriter w("run");
    VisitRun(copy, w);
    out += w.str();
  }
  {
    FieldWriter w("ground_truth");
    VisitTruth(copy, w);
    out += w.str();
  }
  out += "robots:\n";
  for (RunRobotConfig rc : copy.robots) {
    FieldWriter w("x");
    Visit(rc, w);
    // "x:\n  id: 1\n  camera: ..." → "  - id: 1\n    camera: ..."
    std::istringstream lines(w.str());
    std::string line;
    std::getline(lines, line);
    bool first = true;
    while (std::getline(lines, line)) {
      out += (first ? "  - " : "    ") + line.substr(2) + "\n";
      first = false;
    }
  }
  return out;
}

}  // namespace mrloc
