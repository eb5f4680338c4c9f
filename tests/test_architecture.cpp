// The shape of the library (docs/ARCHITECTURE.md): every stage folder of src/ includes only
// the stages before it, the library never includes the Vulkan backend (host/), and the backend
// includes only the compute interface and core. A dependency that runs back up fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace fs = std::filesystem;

namespace {

// What each folder may include (besides itself). The order of the data flow: files and rigs,
// clips, joint tables and models, prediction, evaluation; compute beside them; synthesis
// makes clips.
const std::map<std::string, std::set<std::string>>& allowed() {
  static const std::map<std::string, std::set<std::string>> a = {
      {"core", {}},
      {"rig", {"core"}},
      {"compute", {"core"}},
      {"motion", {"core", "rig"}},
      {"synthesis", {"core", "rig", "motion"}},
      {"learning", {"core", "rig", "motion", "compute"}},
      {"generation", {"core", "rig", "motion", "compute", "learning"}},
      {"evaluation", {"core", "rig", "motion", "compute", "learning", "generation"}},
      {"host", {"core", "compute"}},
  };
  return a;
}

struct Include {
  fs::path file;
  int line;
  std::string target;
};

std::vector<Include> project_includes(const fs::path& dir) {
  std::vector<Include> out;
  const std::regex inc(R"(^\s*#\s*include\s*"([^"]+)\")");
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp") continue;
    std::ifstream f(e.path());
    std::string text;
    int n = 0;
    while (std::getline(f, text)) {
      ++n;
      std::smatch m;
      if (std::regex_search(text, m, inc)) out.push_back({e.path(), n, m[1]});
    }
  }
  return out;
}

}  // namespace

TEST(Architecture, StagesIncludeOnlyTheStagesBeforeThem) {
  const fs::path src = fs::path(ANYRIG_SOURCE_DIR) / "src";
  ASSERT_TRUE(fs::is_directory(src));
  int checked = 0;
  for (const auto& e : fs::directory_iterator(src)) {
    ASSERT_TRUE(e.is_directory()) << e.path() << ": src/ holds stage folders only";
    const std::string stage = e.path().filename().string();
    ASSERT_TRUE(allowed().count(stage)) << "src/" << stage << " is not a stage of docs/ARCHITECTURE.md";
    for (const Include& i : project_includes(e.path())) {
      const auto slash = i.target.find('/');
      ASSERT_NE(slash, std::string::npos)
          << i.file << ":" << i.line << ": include \"" << i.target << "\" names no stage folder";
      const std::string to = i.target.substr(0, slash);
      EXPECT_TRUE(to == stage || allowed().at(stage).count(to))
          << i.file << ":" << i.line << ": " << stage << " includes " << i.target << ", against the flow";
      EXPECT_TRUE(fs::exists(src / i.target)) << i.file << ":" << i.line << ": no file " << i.target;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(Architecture, TheVulkanBackendDependsOnTheComputeInterfaceOnly) {
  const fs::path host = fs::path(ANYRIG_SOURCE_DIR) / "host";
  int checked = 0;
  for (const Include& i : project_includes(host)) {
    const auto slash = i.target.find('/');
    if (slash == std::string::npos) {  // the backend's own headers, beside it
      EXPECT_TRUE(fs::exists(host / i.target)) << i.file << ":" << i.line << ": " << i.target;
    } else {
      EXPECT_TRUE(allowed().at("host").count(i.target.substr(0, slash)))
          << i.file << ":" << i.line << ": the backend includes " << i.target;
    }
    ++checked;
  }
  EXPECT_GT(checked, 3);
}

TEST(Architecture, TheCheckItselfCatchesAnIncludeAgainstTheFlow) {
  // The rule as the tests above apply it, on a made-up include: rig may not include learning.
  EXPECT_FALSE(allowed().at("rig").count("learning"));
  EXPECT_FALSE(allowed().at("compute").count("rig"));
  EXPECT_TRUE(allowed().at("evaluation").count("generation"));
  for (const auto& [stage, deps] : allowed())
    for (const std::string& d : deps) EXPECT_FALSE(allowed().at(d).count(stage)) << stage << " <-> " << d;
}
