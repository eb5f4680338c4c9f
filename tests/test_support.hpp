// Small helpers shared by the test files (not part of the library).
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>

#include "compute/compute.hpp"
#include "core/environment.hpp"
#include "rig/kinematics.hpp"
#include "rig/limbs.hpp"

namespace anyrig::testing {

/// The lowest of a pose's foot points (every leg's foot_points(): ball, toe tip, ankle), its height.
inline double lowest_foot_point(const Rig& rig, const Pose& p) {
  double low = 1e300;
  for (const FootPoints& foot : all_foot_points(rig))
    for (const FootPoint& q : foot) low = std::min(low, foot_point_at(p, q).y());
  return low;
}

/// The real data folder: $ANYRIG_DATA where set and not empty, else ../shared/data beside the
/// project (ANYRIG_DEFAULT_DATA, from CMake).
inline std::filesystem::path data_dir() { return data_folder(); }

/// Skips the test, saying where it looked, when `path` (under data_dir()) is absent.
#define SKIP_WITHOUT(path)                                                                       \
  do {                                                                                           \
    if (!std::filesystem::exists(path))                                                          \
      GTEST_SKIP() << "no real data at " << (path) << " (set ANYRIG_DATA)";                      \
  } while (0)

/// A fresh, empty folder under the system temp dir, unique to this process and `name`.
inline std::filesystem::path temp_dir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("anyrig-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// `pairs` pairs of random curves (uniform in [-1, 1]) of la and lb frames, `ch` channels.
inline DtwBatch random_dtw_batch(int pairs, int la, int lb, int ch, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DtwBatch b;
  b.pairs = pairs;
  b.length_a = la;
  b.length_b = lb;
  b.channels = ch;
  b.a.resize(static_cast<std::size_t>(pairs) * la * ch);
  b.b.resize(static_cast<std::size_t>(pairs) * lb * ch);
  for (auto& v : b.a) v = u(rng);
  for (auto& v : b.b) v = u(rng);
  return b;
}

/// What one run of the anyrig command gave.
struct CliRun {
  int code = -1;    ///< exit status (-1: killed by a signal)
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

#ifdef ANYRIG_BINARY
/// The anyrig binary with `args` (shell words), stdout and stderr kept; stderr passes through
/// dir / "stderr.txt".
inline CliRun run_anyrig(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path err = dir / "stderr.txt";
  CliRun r;
  FILE* p = ::popen((std::string(ANYRIG_BINARY) + " " + args + " 2>" + err.string()).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(err, std::ios::binary);
  r.err.assign(std::istreambuf_iterator<char>(f), {});
  return r;
}

/// A fresh folder `name` (temp_dir) holding `rigs` procedural walks made by `anyrig synth
/// --seed seed` in `walks`/, and model.json, a walk model trained on them by `anyrig train
/// --backend cpu`. Throws std::runtime_error with the command's stderr where either fails.
inline std::filesystem::path trained_cli_dir(const std::string& name, int rigs, int seed,
                                             const std::string& walks = "walks") {
  const std::filesystem::path p = temp_dir(name);
  for (const std::string& args :
       {"synth --out " + (p / walks).string() + " --rigs " + std::to_string(rigs) + " --seed " + std::to_string(seed),
        "train --backend cpu --data " + (p / walks).string() + " -o " + (p / "model.json").string()}) {
    const CliRun r = run_anyrig(args, p);
    if (r.code != 0) throw std::runtime_error("anyrig " + args + ": exit " + std::to_string(r.code) + ": " + r.err);
  }
  return p;
}
#endif

/// The last line of `s` (stderr's error comes after any progress lines).
inline std::string last_line(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto nl = s.rfind('\n');
  return nl == std::string::npos ? s : s.substr(nl + 1);
}

}  // namespace anyrig::testing
