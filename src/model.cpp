#include "model.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "error.hpp"
#include "fileio.hpp"

namespace anyrig {

using json = nlohmann::json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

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

void TrainOptions::check() const {
  clip.check();
  kmeans.check();
  regression.check();
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
}

RowMatrix design_matrix(const Model& model, const RowMatrix& raw) {
  const RowMatrix s = model.rig_std.apply(raw);
  RowMatrix x(s.rows(), s.cols() + 1);
  x.leftCols(s.cols()) = s;
  x.col(s.cols()).setOnes();
  return x;
}

Model train_model(const std::vector<Clip>& clips, const TrainOptions& options, Compute& compute,
                  TrainReport* report, const Progress& progress) {
  options.check();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (clips.empty()) throw InputError("train: no clips to train on");
  TrainReport rep;
  rep.backend = compute.name();
  Model model;
  model.fps = options.clip.fps;
  model.heading = options.clip.heading;
  model.features = options.features;
  model.solver = options.regression.solver;
  model.alpha = options.regression.alpha;
  model.iterations = options.regression.iterations;
  model.ridge = options.regression.ridge;

  auto t0 = std::chrono::steady_clock::now();
  int T = options.frames;
  if (T == 0) {
    T = clips[0].frames;
    for (const Clip& c : clips) T = std::min(T, c.frames);
  }
  model.frames = T;
  const JointTable table = build_joint_table(clips, options.features, T);
  model.rig_std = Standardiser::fit(table.rig);
  RowMatrix X = design_matrix(model, table.rig);
  RowMatrix points = X.leftCols(table.rig.cols());
  if (options.features.curve) {
    model.curve_std = Standardiser::fit(table.curve);
    RowMatrix both(points.rows(), points.cols() + table.curve.cols());
    both << points, model.curve_std.apply(table.curve);
    points = std::move(both);
  }
  rep.seconds["joint_table"] = seconds_since(t0);
  say("joint table: " + std::to_string(table.rows()) + " joints from " + std::to_string(clips.size()) +
      " clips, T = " + std::to_string(T) + " frames, " + std::to_string(points.cols()) + " clustering features");

  t0 = std::chrono::steady_clock::now();
  std::vector<std::string> names;
  for (const Clip& c : clips) names.push_back(c.source);
  const Clustering cl = cluster_joints(points, table.clip, names, options.kmeans, compute);
  rep.seconds["kmeans"] = seconds_since(t0);
  model.centroids = cl.centroids;
  model.sizes = cl.sizes;
  say("k-means: k = " + std::to_string(cl.centroids.rows()) + ", " + std::to_string(cl.iterations) +
      " iterations" + (cl.converged ? " (converged)" : " (stopped at the maximum)"));

  const int k = static_cast<int>(cl.centroids.rows());
  const std::vector<ClusterGram> grams = cluster_grams(X, table.targets, cl.labels, k);
  t0 = std::chrono::steady_clock::now();
  std::vector<RowMatrix> gd;
  bool gd_ok = true;
  std::string gd_error;
  try {
    gd = fit_gradient_descent(grams, options.regression, compute);
  } catch (const UsageError& e) {
    if (options.regression.solver == "gd") throw;
    gd_ok = false;
    gd_error = e.what();
  }
  rep.seconds["gradient_descent"] = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  std::vector<RowMatrix> exact = fit_exact(grams, options.regression.ridge);
  rep.seconds["exact_solve"] = seconds_since(t0);
  rep.gd_cost = gd_ok ? regression_cost(grams, gd) : std::nan("");
  rep.exact_cost = regression_cost(grams, exact);
  say("regression: gradient descent cost " + (gd_ok ? std::to_string(rep.gd_cost) : std::string("diverged")) +
      ", exact solve cost " + std::to_string(rep.exact_cost));
  model.theta = options.regression.solver == "gd" ? std::move(gd) : std::move(exact);
  fill_empty_clusters(model.theta, grams, model.centroids);

  model.train_clips = static_cast<int>(clips.size());
  model.train_joints = table.rows();
  model.train_sources = names;
  rep.clips = model.train_clips;
  rep.joints = model.train_joints;
  rep.k = k;
  rep.frames = T;
  rep.kmeans_iterations = cl.iterations;
  rep.kmeans_converged = cl.converged;
  if (report) *report = rep;
  return model;
}

RowMatrix predict_curves(const Model& model, const Skeleton& rig, const Reference& reference,
                         std::vector<int>* labels) {
  const RowMatrix raw = rig_features(rig, reference, model.features);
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
  j["config"] = {{"fps", m.fps},
                 {"frames", m.frames},
                 {"features", m.features.to_string()},
                 {"k", m.k()},
                 {"solver", m.solver},
                 {"alpha", m.alpha},
                 {"iterations", m.iterations},
                 {"ridge", m.ridge},
                 {"heading", m.heading},
                 {"rotation_order", m.rotation_order},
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
    m.fps = rc.at("fps").get<double>();
    m.frames = rc.at("frames").get<int>();
    m.features = FeatureSet::parse(rc.at("features").get<std::string>());
    const int k = rc.at("k").get<int>();
    m.solver = rc.at("solver").get<std::string>();
    m.alpha = rc.at("alpha").get<double>();
    m.iterations = rc.at("iterations").get<int>();
    m.ridge = rc.at("ridge").get<double>();
    m.heading = rc.at("heading").get<bool>();
    m.rotation_order = rc.at("rotation_order").get<std::string>();
    if (m.rotation_order != "ZYX") throw std::runtime_error("unknown rotation order " + m.rotation_order);
    if (!(m.fps > 0) || m.frames < 1 || k < 1) throw std::runtime_error("fps, frames and k must be positive");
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
