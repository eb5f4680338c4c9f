#include "learning/model.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/error.hpp"
#include "core/fileio.hpp"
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

// Readers that name what is wrong; the caller adds the file.
struct Reader {
  const json& j;
  const json& at(const char* key) const {
    if (!j.is_object() || !j.contains(key)) throw std::runtime_error(std::string("missing \"") + key + "\"");
    return j.at(key);
  }
};

std::vector<double> vec3_json(const std::vector<Vec3>& v) {
  std::vector<double> out;
  for (const Vec3& p : v) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

RowMatrix matrix_from(const json& a, Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != rows)
    throw std::runtime_error(what + " should have " + std::to_string(rows) + " rows");
  RowMatrix m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const json& row = a[r];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols)
      throw std::runtime_error(what + " row " + std::to_string(r) + " should have " + std::to_string(cols) + " values");
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw std::runtime_error(what + " holds a value that is not a number");
      m(r, c) = row[c].get<double>();
      if (!std::isfinite(m(r, c))) throw std::runtime_error(what + " holds a non-finite value");
    }
  }
  return m;
}

Eigen::RowVectorXd vector_from(const json& a, Eigen::Index n, const std::string& what) {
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

RowMatrix predict_curves(const Model& model, const Rig& rig, std::vector<int>* labels) {
  const RowMatrix raw = rig_features(rig, model.features);
  const RowMatrix X = design_matrix(model, raw);
  const int f = static_cast<int>(raw.cols());
  RowMatrix out(rig.size(), kChannels * model.frames);
  if (labels) labels->assign(rig.size(), 0);
  for (int j = 0; j < rig.size(); ++j) {
    // a new rig has no curve: assign on the rig features alone
    const Eigen::RowVectorXd p = X.row(j).head(f);
    const int c = nearest_centroid(model.centroids, p.data(), f);
    out.row(j) = X.row(j) * model.theta[c];
    if (labels) (*labels)[j] = c;
  }
  return out;
}

void save_model(const std::filesystem::path& path, const Model& m) {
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
  write_file_atomic(path, j.dump() + "\n");
}

Model load_model(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file, 0, std::string("not an anyrig model (or a truncated one): JSON error at byte ") +
                                  std::to_string(e.byte));
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != Model::kFormatName)
    throw InputError(file, 0, "not an anyrig model (no \"format\": \"anyrig-model\")");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != Model::kFormatVersion)
    throw InputError(file, 0, "anyrig model format version " + (j.contains("version") ? j["version"].dump() : std::string("?")) +
                                  "; this anyrig reads version " + std::to_string(Model::kFormatVersion));
  Model m;
  try {
    const json& c = Reader{j}.at("config");
    Reader rc{c};
    m.clip.fps = rc.at("fps").get<double>();
    m.frames = rc.at("frames").get<int>();
    m.features = FeatureSet::parse(rc.at("features").get<std::string>());
    const int k = rc.at("k").get<int>();
    m.regression.solver = parse_solver(rc.at("solver").get<std::string>());
    m.regression.alpha = rc.at("alpha").get<double>();
    m.regression.iterations = rc.at("iterations").get<int>();
    m.regression.ridge = rc.at("ridge").get<double>();
    m.clip.heading = rc.at("heading").get<bool>();
    m.rotation_order = rc.at("rotation_order").get<std::string>();
    if (m.rotation_order != "ZYX") throw std::runtime_error("unknown rotation order " + m.rotation_order);
    // keys added for the walk method; a model written before them is the paper's
    if (c.contains("method")) m.method = parse_method(c.at("method").get<std::string>());
    if (c.contains("reference")) m.clip.reference = parse_reference_mode(c.at("reference").get<std::string>());
    if (c.contains("cycle_seconds")) m.cycle_seconds = c.at("cycle_seconds").get<double>();
    if (c.contains("cycles")) m.train_cycles = c.at("cycles").get<int>();
    if (c.contains("stance")) m.stance = c.at("stance").get<std::vector<double>>();
    if (!m.stance.empty() && m.stance.size() != 2 * static_cast<std::size_t>(m.frames))
      throw std::runtime_error("stance should have 2 x frames values");
    if (c.contains("hub_path") && !c.at("hub_path").empty()) {
      const auto v = c.at("hub_path").get<std::vector<double>>();
      if (v.size() != 3 * static_cast<std::size_t>(m.frames)) throw std::runtime_error("hub_path should have 3 x frames values");
      for (int t = 0; t < m.frames; ++t) m.hub_path.emplace_back(v[3 * t], v[3 * t + 1], v[3 * t + 2]);
    }
    if (m.method == Method::walk && m.hub_path.size() != static_cast<std::size_t>(m.frames))
      throw std::runtime_error("a walk model needs its hub_path");
    if (m.method == Method::walk && !(m.cycle_seconds > 0)) throw std::runtime_error("a walk model needs cycle_seconds > 0");
    if (!(m.clip.fps > 0) || m.frames < 1 || k < 1) throw std::runtime_error("fps, frames and k must be positive");
    const int f = m.features.rig_count();
    const int dims = f + (m.features.curve ? 3 * m.frames : 0);
    Reader r{j};
    m.rig_std.mean = vector_from(r.at("feature_mean"), f, "feature_mean");
    m.rig_std.sd = vector_from(r.at("feature_sd"), f, "feature_sd");
    if (m.features.curve) {
      m.curve_std.mean = vector_from(r.at("curve_mean"), 3 * m.frames, "curve_mean");
      m.curve_std.sd = vector_from(r.at("curve_sd"), 3 * m.frames, "curve_sd");
    }
    m.centroids = matrix_from(r.at("centroids"), k, dims, "centroids");
    m.sizes = r.at("cluster_sizes").get<std::vector<int>>();
    if (static_cast<int>(m.sizes.size()) != k) throw std::runtime_error("cluster_sizes should have k entries");
    const json& th = r.at("theta");
    if (!th.is_array() || static_cast<int>(th.size()) != k) throw std::runtime_error("theta should have k clusters");
    for (int i = 0; i < k; ++i)
      m.theta.push_back(matrix_from(th[i], f + 1, kChannels * m.frames, "theta[" + std::to_string(i) + "]"));
    const json& tr = r.at("training");
    Reader rt{tr};
    m.train_clips = rt.at("clips").get<int>();
    m.train_joints = rt.at("joints").get<int>();
    m.train_sources = rt.at("sources").get<std::vector<std::string>>();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file, 0, std::string("corrupt anyrig model: ") + e.what());
  }
  return m;
}

}  // namespace anyrig
