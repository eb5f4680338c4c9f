#include "learning/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/limits.hpp"
#include "learning/kmeans.hpp"

namespace anyrig {

using json = nlohmann::json;

namespace {

json matrix_json(const RowMatrix& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

json vector_json(const Eigen::RowVectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// Readers that name the field and what is wrong with it; the caller adds the file. Numbers
// are read as JSON numbers, checked finite and within their range (whole numbers also
// integral) before they are converted, so that no value can overflow a cast.
[[noreturn]] void bad_field(const std::string& field, const std::string& what) {
  throw std::runtime_error("\"" + field + "\" " + what);
}

struct Reader {
  const json& j;
  std::string prefix;  ///< "config." for the fields inside "config"
  const json& at(const char* key) const {
    if (!j.is_object() || !j.contains(key)) throw std::runtime_error("missing \"" + prefix + key + "\"");
    return j.at(key);
  }
  bool has(const char* key) const { return j.is_object() && j.contains(key); }
  std::string name(const char* key) const { return prefix + key; }
  std::string text(const char* key) const {
    const json& v = at(key);
    if (!v.is_string()) bad_field(name(key), "should be a string");
    return v.get<std::string>();
  }
  bool flag(const char* key) const {
    const json& v = at(key);
    if (!v.is_boolean()) bad_field(name(key), "should be true or false");
    return v.get<bool>();
  }
};

std::string range_text(double lo, double hi, bool lo_open) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s%.17g, %.17g]", lo_open ? "(" : "[", lo, hi);
  return buf;
}

/// A finite number in [lo, hi] ((lo, hi] where lo_open).
double number_in(const json& v, const std::string& field, double lo, double hi, bool lo_open = false) {
  if (!v.is_number()) bad_field(field, "should be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d > hi || (lo_open ? !(d > lo) : !(d >= lo)))
    bad_field(field, "is " + v.dump() + ", outside " + range_text(lo, hi, lo_open));
  return d;
}

/// A whole number in [lo, hi] (written as an integer, or as a number with no fraction).
long long integer_in(const json& v, const std::string& field, long long lo, long long hi) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi) || static_cast<long long>(u) < lo)
      bad_field(field, "is " + v.dump() + ", outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<long long>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < lo || i > hi)
      bad_field(field, "is " + v.dump() + ", outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return i;
  }
  if (!v.is_number()) bad_field(field, "should be a whole number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d != std::floor(d)) bad_field(field, "is " + v.dump() + ", not a whole number");
  if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
    bad_field(field, "is " + v.dump() + ", outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<long long>(d);
}

int int_in(const json& v, const std::string& field, int lo, int hi) { return static_cast<int>(integer_in(v, field, lo, hi)); }

/// An array of exactly `n` finite numbers in [lo, hi], its size checked before anything is read.
std::vector<double> numbers_in(const json& v, const std::string& field, std::size_t n, double lo, double hi) {
  if (!v.is_array()) bad_field(field, "should be an array");
  if (v.size() != n)
    bad_field(field, "has " + std::to_string(v.size()) + " values, expected " + std::to_string(n) + " (for the frames)");
  std::vector<double> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(number_in(v[i], field + "[" + std::to_string(i) + "]", lo, hi));
  return out;
}

std::vector<double> vec3_json(const std::vector<Vec3>& v) {
  std::vector<double> out;
  for (const Vec3& p : v) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

// A rows x cols matrix of finite numbers; every row's size is checked before the matrix is
// allocated, so that a short file cannot ask for a large allocation.
RowMatrix matrix_from(const json& a, Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != rows)
    throw std::runtime_error(what + " should have " + std::to_string(rows) + " rows");
  for (Eigen::Index r = 0; r < rows; ++r)
    if (!a[r].is_array() || static_cast<Eigen::Index>(a[r].size()) != cols)
      throw std::runtime_error(what + " row " + std::to_string(r) + " should have " + std::to_string(cols) + " values");
  RowMatrix m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const json& row = a[r];
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw std::runtime_error(what + " holds a value that is not a number");
      m(r, c) = row[c].get<double>();
      if (!std::isfinite(m(r, c))) throw std::runtime_error(what + " holds a non-finite value");
    }
  }
  return m;
}

Eigen::RowVectorXd vector_from(const json& a, Eigen::Index n, const std::string& what) {
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != n)
    throw std::runtime_error(what + " row 0 should have " + std::to_string(n) + " values");
  return matrix_from(json::array({a}), 1, n, what).row(0);
}

}  // namespace

const char* method_name(Method m) { return m == Method::paper ? "paper" : "walk"; }

Method parse_method(const std::string& name) {
  if (name == "paper") return Method::paper;
  if (name == "walk") return Method::walk;
  throw std::invalid_argument("unknown method '" + name + "' (paper or walk)");
}

RowMatrix design_matrix(const Model& model, const RowMatrix& raw) {
  const RowMatrix s = model.rig_std.apply(raw);
  RowMatrix x(s.rows(), s.cols() + 1);
  x.leftCols(s.cols()) = s;
  x.col(s.cols()).setOnes();
  return x;
}

void spread_over_segments(const Rig& rig, RowMatrix& out, int T) {
  const Skeleton& s = rig.skeleton;
  for (int j = 0; j < rig.size(); ++j) {
    if (!rig.layout.body(j) || !rig.layout.segment(s.joints[j].parent)) continue;
    std::vector<int> cut;  // the segments from the body parent down to j
    for (int p = s.joints[j].parent; rig.layout.segment(p); p = s.joints[p].parent) cut.push_back(p);
    double total = s.joints[j].offset.norm();
    for (int c : cut) total += s.joints[c].offset.norm();
    if (total <= 0) continue;
    for (int c : cut)
      for (int a = 0; a < 3; ++a)
        out.row(c).segment(static_cast<Eigen::Index>(a) * T, T) =
            out.row(j).segment(static_cast<Eigen::Index>(a) * T, T) * (s.joints[c].offset.norm() / total);
  }
}

int long_bone_bit(BodyRole role, LongBone bone) {
  if (bone == LongBone::none || (role != BodyRole::arm && role != BodyRole::leg)) return 0;
  return 1 << (kBodyRoles + (role == BodyRole::leg ? 2 : 0) + (bone == LongBone::lower ? 1 : 0));
}

int part_bits(BodyRole role, LongBone bone) { return (1 << static_cast<int>(role)) | long_bone_bit(role, bone); }

namespace {

// The nearest centroid to a joint's features among the clusters that hold joints of its body
// part and, at the end of a long bone, of the same bone (Model::cluster_parts), else of its
// part; the nearest of all where the model does not know the parts or none holds that part.
// `knows_bones`: whether the model's cluster_parts hold long-bone bits at all.
int nearest_cluster(const Model& model, bool knows_bones, const RigLayout& layout, LongBone bone, int j,
                    const double* point, int dims) {
  if (model.cluster_parts.size() != static_cast<std::size_t>(model.k()) || layout.roles.empty())
    return nearest_centroid(model.centroids, point, dims);
  const int part = 1 << static_cast<int>(layout.roles[j].role);
  const int same_bone = long_bone_bit(layout.roles[j].role, bone);  // the bit names the part too
  std::vector<char> holds(model.k());
  auto among = [&](int bits) {
    for (int c = 0; c < model.k(); ++c) holds[c] = (model.cluster_parts[c] & bits) == bits;
    return nearest_centroid(model.centroids, point, dims, &holds);
  };
  int best = knows_bones && same_bone != 0 ? among(same_bone) : -1;
  if (best < 0) best = among(part);
  return best >= 0 ? best : nearest_centroid(model.centroids, point, dims);
}

}  // namespace

RowMatrix predict_curves(const Model& model, const Rig& rig, std::vector<int>* labels) {
  if (static_cast<std::int64_t>(rig.size()) * model.frames > limits::kMaxPoses)
    throw std::invalid_argument("a model of T = " + std::to_string(model.frames) + " frames on a rig of " +
                                std::to_string(rig.size()) + " joints is more than the " +
                                std::to_string(limits::kMaxPoses) + " poses anyrig holds (docs/LIMITS.md)");
  const RowMatrix raw = rig_features(rig, model.features);
  const RowMatrix X = design_matrix(model, raw);
  const int f = static_cast<int>(raw.cols());
  RowMatrix out(rig.size(), kChannels * model.frames);
  if (labels) labels->assign(rig.size(), 0);
  const int T = model.frames;
  const std::vector<LongBone> bones = long_bone_ends(rig);
  const bool knows_bones = std::any_of(model.cluster_parts.begin(), model.cluster_parts.end(),
                                       [](int bits) { return bits >> kBodyRoles != 0; });
  for (int j = 0; j < rig.size(); ++j) {
    if (!rig.layout.body(j)) {
      // an extra: no rotation from its rest relation, its bone where the reference pose has it
      const int parent = rig.skeleton.joints[j].parent;
      const Vec3 bone = parent >= 0 ? Vec3(rig.reference.joints[j] - rig.reference.joints[parent]) : Vec3::Zero();
      out.row(j).setZero();
      for (int a = 0; a < 3; ++a) out.row(j).segment(static_cast<Eigen::Index>(a) * T, T).setConstant(bone[a]);
      continue;
    }
    // a new rig has no curve: assign on the rig features alone
    const Eigen::RowVectorXd p = X.row(j).head(f);
    const int c = nearest_cluster(model, knows_bones, rig.layout, bones[j], j, p.data(), f);
    out.row(j) = X.row(j) * model.theta[c];
    if (labels) (*labels)[j] = c;
    if (model.peak_gain.size() == 3 * static_cast<std::size_t>(model.k()))
      for (int a = 0; a < 3; ++a) {
        auto curve = out.row(j).segment(target_index(a, 0, model.frames), model.frames);
        const double mean = curve.mean(), g = model.peak_gain[3 * static_cast<std::size_t>(c) + a];
        curve = (curve.array() - mean) * g + mean;
      }
  }
  spread_over_segments(rig, out, T);
  return out;
}

std::string format_model(const Model& m) {
  json j;
  j["format"] = Model::kFormatName;
  j["version"] = Model::kFormatVersion;
  j["config"] = {{"fps", m.clip.fps},
                 {"frames", m.frames},
                 {"features", m.features.to_string()},
                 {"k", m.k()},
                 {"solver", solver_name(m.regression.solver)},
                 {"alpha", m.regression.alpha},
                 {"iterations", m.regression.iterations},
                 {"ridge", m.regression.ridge},
                 {"heading", m.clip.heading},
                 {"rotation_order", m.rotation_order},
                 {"method", method_name(m.method)},
                 {"reference", reference_mode_name(m.clip.reference)},
                 {"cycle_seconds", m.cycle_seconds},
                 {"cycles", m.train_cycles},
                 {"stance", m.stance},
                 {"hub_path", vec3_json(m.hub_path)},
                 {"target_layout", "rows: rig features then bias; columns: tx,ty,tz,rx,ry,rz blocks of T frames"}};
  if (!m.peak_gain.empty()) j["config"]["peak_gain"] = m.peak_gain;  // walk models only
  if (!m.cluster_parts.empty()) j["config"]["cluster_parts"] = m.cluster_parts;
  if (m.foot_clearance > 0) j["config"]["foot_clearance"] = m.foot_clearance;
  if (m.arm_swing > 0) j["config"]["arm_swing"] = m.arm_swing;
  if (m.pace.known())
    j["config"]["pace"] = {{"speed_mean", m.pace.mean}, {"speed_min", m.pace.min}, {"speed_max", m.pace.max},
                           {"cadence_a", m.pace.cadence_a}, {"cadence_b", m.pace.cadence_b},
                           {"cadence_min", m.pace.cadence_min}, {"cadence_max", m.pace.cadence_max},
                           {"slope", m.pace.slope}};
  if (m.pace.known() && m.pace.foot_clearance_slope != 0)
    j["config"]["pace"]["foot_clearance_slope"] = m.pace.foot_clearance_slope;
  if (m.pace.known() && m.pace.arm_swing_slope != 0) j["config"]["pace"]["arm_swing_slope"] = m.pace.arm_swing_slope;
  j["feature_mean"] = vector_json(m.rig_std.mean);
  j["feature_sd"] = vector_json(m.rig_std.sd);
  if (m.features.curve) {
    j["curve_mean"] = vector_json(m.curve_std.mean);
    j["curve_sd"] = vector_json(m.curve_std.sd);
  }
  j["centroids"] = matrix_json(m.centroids);
  j["cluster_sizes"] = m.sizes;
  json th = json::array();
  for (const RowMatrix& t : m.theta) th.push_back(matrix_json(t));
  j["theta"] = std::move(th);
  j["training"] = {{"clips", m.train_clips}, {"joints", m.train_joints}, {"sources", m.train_sources}};
  // Names that are not valid UTF-8 (a file name read as bytes) are written with U+FFFD in
  // place of the bad bytes rather than failing after the training.
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

void save_model(const std::filesystem::path& path, const Model& m) { write_file_atomic(path, format_model(m)); }

void save_model(OutputSet& outputs, const std::filesystem::path& path, const Model& m) { outputs.stage(path, format_model(m)); }

namespace {

// The "config" object: every field range-checked (docs/LIMITS.md); `k` receives the cluster count.
void read_config(const Reader& rc, Model& m, int& k) {
  constexpr int kMaxInt = std::numeric_limits<int>::max();
  m.clip.fps = number_in(rc.at("fps"), rc.name("fps"), 0, limits::kMaxFps, true);
  m.frames = int_in(rc.at("frames"), rc.name("frames"), 1, limits::kMaxFrames);
  m.features = FeatureSet::parse(rc.text("features"));
  k = int_in(rc.at("k"), rc.name("k"), 1, limits::kMaxJoints);
  const std::string solver = rc.text("solver");
  if (solver != "gd" && solver != "exact") bad_field(rc.name("solver"), "is '" + solver + "', not gd or exact");
  m.regression.solver = parse_solver(solver);
  m.regression.alpha = number_in(rc.at("alpha"), rc.name("alpha"), 0, std::numeric_limits<double>::max(), true);
  m.regression.iterations = int_in(rc.at("iterations"), rc.name("iterations"), 1, kMaxInt);
  m.regression.ridge = number_in(rc.at("ridge"), rc.name("ridge"), 0, std::numeric_limits<double>::max());
  m.clip.heading = rc.flag("heading");
  m.rotation_order = rc.text("rotation_order");
  if (m.rotation_order != "ZYX") throw std::runtime_error("unknown rotation order " + m.rotation_order);
  // keys added for the walk method; a model written before them is the paper's
  if (rc.has("method")) m.method = parse_method(rc.text("method"));
  if (rc.has("reference")) m.clip.reference = parse_reference_mode(rc.text("reference"));
  if (rc.has("cycle_seconds"))
    m.cycle_seconds = number_in(rc.at("cycle_seconds"), rc.name("cycle_seconds"), 0, limits::kMaxCycleSeconds);
  if (rc.has("cycles")) m.train_cycles = int_in(rc.at("cycles"), rc.name("cycles"), 0, kMaxInt);
  const std::size_t T = static_cast<std::size_t>(m.frames);
  if (rc.has("stance") && !(rc.at("stance").is_array() && rc.at("stance").empty()))
    m.stance = numbers_in(rc.at("stance"), rc.name("stance"), 2 * T, 0, 1);
  if (rc.has("hub_path") && !rc.at("hub_path").empty()) {
    const double big = std::numeric_limits<double>::max();
    const auto v = numbers_in(rc.at("hub_path"), rc.name("hub_path"), 3 * T, -big, big);
    for (std::size_t t = 0; t < T; ++t) m.hub_path.emplace_back(v[3 * t], v[3 * t + 1], v[3 * t + 2]);
  }
  if (rc.has("peak_gain") && !(rc.at("peak_gain").is_array() && rc.at("peak_gain").empty()))
    m.peak_gain = numbers_in(rc.at("peak_gain"), rc.name("peak_gain"), 3 * static_cast<std::size_t>(k), 0, 100);
  if (rc.has("foot_clearance")) m.foot_clearance = number_in(rc.at("foot_clearance"), rc.name("foot_clearance"), 0, 1);
  if (rc.has("arm_swing")) m.arm_swing = number_in(rc.at("arm_swing"), rc.name("arm_swing"), 0, 2);
  if (rc.has("cluster_parts") && !(rc.at("cluster_parts").is_array() && rc.at("cluster_parts").empty()))
    for (double v : numbers_in(rc.at("cluster_parts"), rc.name("cluster_parts"), static_cast<std::size_t>(k), 0,
                               (1 << kPartBits) - 1)) {
      if (v != std::floor(v)) bad_field(rc.name("cluster_parts"), "should hold whole numbers (bit masks of body parts)");
      m.cluster_parts.push_back(static_cast<int>(v));
    }
  if (rc.has("pace")) {
    const Reader p{rc.at("pace"), rc.name("pace") + "."};
    const double big = 1e6;
    m.pace.mean = number_in(p.at("speed_mean"), p.name("speed_mean"), 0, big);
    m.pace.min = number_in(p.at("speed_min"), p.name("speed_min"), 0, big);
    m.pace.max = number_in(p.at("speed_max"), p.name("speed_max"), 0, big);
    m.pace.cadence_a = number_in(p.at("cadence_a"), p.name("cadence_a"), -big, big);
    m.pace.cadence_b = number_in(p.at("cadence_b"), p.name("cadence_b"), -big, big);
    m.pace.cadence_min = number_in(p.at("cadence_min"), p.name("cadence_min"), 0, big);
    m.pace.cadence_max = number_in(p.at("cadence_max"), p.name("cadence_max"), 0, big);
    m.pace.slope = numbers_in(p.at("slope"), p.name("slope"), 3 * static_cast<std::size_t>(k) * T, -big, big);
    // per height per second: a peak (a share of the body or of the arm) that moves more than
    // ten times itself over a speed of one height a second is no walk's
    if (p.has("foot_clearance_slope"))
      m.pace.foot_clearance_slope = number_in(p.at("foot_clearance_slope"), p.name("foot_clearance_slope"), -10, 10);
    if (p.has("arm_swing_slope"))
      m.pace.arm_swing_slope = number_in(p.at("arm_swing_slope"), p.name("arm_swing_slope"), -10, 10);
    if (!(m.pace.min <= m.pace.mean && m.pace.mean <= m.pace.max && m.pace.max > 0))
      bad_field(p.name("speed_mean"), "should lie between speed_min and speed_max");
  }
  if (m.method == Method::walk && m.hub_path.size() != T) throw std::runtime_error("a walk model needs its hub_path");
  if (m.method == Method::walk && !(m.cycle_seconds > 0))
    bad_field(rc.name("cycle_seconds"), "should be positive in a walk model");
}

// The arrays: statistics, centroids, coefficients (sizes from the config, each checked before
// it is allocated) and the training record.
void read_arrays(const Reader& r, Model& m, int k) {
  const int f = m.features.rig_count();
  const int dims = f + (m.features.curve ? 3 * m.frames : 0);
  m.rig_std.mean = vector_from(r.at("feature_mean"), f, "feature_mean");
  m.rig_std.sd = vector_from(r.at("feature_sd"), f, "feature_sd");
  if (m.features.curve) {
    m.curve_std.mean = vector_from(r.at("curve_mean"), 3 * m.frames, "curve_mean");
    m.curve_std.sd = vector_from(r.at("curve_sd"), 3 * m.frames, "curve_sd");
  }
  m.centroids = matrix_from(r.at("centroids"), k, dims, "centroids");
  const json& sizes = r.at("cluster_sizes");
  if (!sizes.is_array() || static_cast<int>(sizes.size()) != k) throw std::runtime_error("cluster_sizes should have k entries");
  for (std::size_t i = 0; i < sizes.size(); ++i)
    m.sizes.push_back(int_in(sizes[i], "cluster_sizes[" + std::to_string(i) + "]", 0, std::numeric_limits<int>::max()));
  const json& th = r.at("theta");
  if (!th.is_array() || static_cast<int>(th.size()) != k) throw std::runtime_error("theta should have k clusters");
  for (int i = 0; i < k; ++i)
    m.theta.push_back(matrix_from(th[i], f + 1, kChannels * m.frames, "theta[" + std::to_string(i) + "]"));
  const Reader rt{r.at("training"), "training."};
  m.train_clips = int_in(rt.at("clips"), rt.name("clips"), 0, std::numeric_limits<int>::max());
  m.train_joints = int_in(rt.at("joints"), rt.name("joints"), 0, std::numeric_limits<int>::max());
  const json& sources = rt.at("sources");
  if (!sources.is_array()) bad_field(rt.name("sources"), "should be an array of file names");
  for (const json& name : sources) {
    if (!name.is_string()) bad_field(rt.name("sources"), "should be an array of file names");
    m.train_sources.push_back(name.get<std::string>());
  }
}

// The message of a JSON library error without its "[json.exception....] " prefix.
std::string json_reason(const json::exception& e) {
  std::string what = e.what();
  const std::size_t close = what.find("] ");
  return close == std::string::npos ? what : what.substr(close + 2);
}

}  // namespace

Model load_model(const std::filesystem::path& path) {
  const std::string text = read_file(path, limits::kMaxModelBytes);
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file, 0, std::string("not an anyrig model (or a truncated one): JSON error at byte ") +
                                  std::to_string(e.byte));
  } catch (const json::exception& e) {  // a number beyond a double (1e999)
    throw InputError(file, 0, "corrupt anyrig model: " + json_reason(e));
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != Model::kFormatName)
    throw InputError(file, 0, "not an anyrig model (no \"format\": \"anyrig-model\")");
  const json* version = j.contains("version") ? &j["version"] : nullptr;
  const bool same = version && ((version->is_number_unsigned() && version->get<std::uint64_t>() == Model::kFormatVersion) ||
                                (version->is_number_integer() && version->get<std::int64_t>() == Model::kFormatVersion));
  if (!same)
    throw InputError(file, 0, "anyrig model format version " + (version ? version->dump() : std::string("?")) +
                                  "; this anyrig reads version " + std::to_string(Model::kFormatVersion));
  Model m;
  try {
    int k = 0;
    read_config(Reader{Reader{j, ""}.at("config"), "config."}, m, k);
    read_arrays(Reader{j, ""}, m, k);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file, 0, std::string("corrupt anyrig model: ") + e.what());
  }
  return m;
}

}  // namespace anyrig
