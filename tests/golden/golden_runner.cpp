// Golden regression runner (style.md practice 10). One ctest test per case directory
// data/golden/<case>/ holding case.yaml:
//
//   tool: evaluate-trajectory          # a binary in build/bin
//   args: [--estimate, "${SHARED}/trajectories/KITTI_00_ORB.txt", -o, "${OUT}/report.yaml"]
//   exit_code: 0                       # expected exit status (default 0)
//   stdout: report.yaml                # optional: capture standard output into ${OUT}/<name>
//   stderr_regex: "error: .*"          # optional: standard error must match (ECMAScript)
//   outputs:                           # files compared with expected copies in the case dir
//     - {actual: report.yaml, expected: expected_report.yaml, compare: yaml,
//        tolerance: {default: {abs: 1e-9, rel: 1e-9}, ate: {abs: 1e-6}}}
//   absent: [partial.yaml]             # files in ${OUT} that must not exist afterwards
//
// ${CASE}, ${SHARED}, ${DATA} and ${OUT} are substituted in args. compare is yaml (numbers with
// tolerances by dotted key or key prefix, everything else exactly), csv (per-column
// tolerances), or exact (byte for byte). With --bless the actual outputs replace the expected
// ones after a diff is shown (scripts/bless-golden).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>

#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

struct Tolerance {
  double abs = 0.0;
  double rel = 0.0;
};

struct Paths {
  fs::path case_dir, bin_dir, shared_dir, data_dir, out_dir;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string substitute(std::string s, const Paths& p) {
  const std::pair<std::string, std::string> vars[] = {{"${CASE}", p.case_dir.string()},
                                                      {"${SHARED}", p.shared_dir.string()},
                                                      {"${DATA}", p.data_dir.string()},
                                                      {"${OUT}", p.out_dir.string()},
                                                      {"${BIN}", p.bin_dir.string()}};
  for (const auto& [k, v] : vars) {
    for (std::size_t pos = s.find(k); pos != std::string::npos; pos = s.find(k, pos + v.size())) {
      s.replace(pos, k.size(), v);
    }
  }
  return s;
}

// Runs argv with stdout/stderr redirected to files; returns the exit status (128+signal).
int run(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, cargv[0], &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    std::cerr << "cannot start " << argv[0] << ": " << std::strerror(rc) << '\n';
    return -1;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

bool as_number(const std::string& s, double& v) {
  if (s == ".nan" || s == "nan") {
    v = std::nan("");
    return true;
  }
  if (s == ".inf") { v = INFINITY; return true; }
  if (s == "-.inf") { v = -INFINITY; return true; }
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

bool numbers_match(double a, double e, const Tolerance& t) {
  if (std::isnan(a) || std::isnan(e)) return std::isnan(a) && std::isnan(e);
  if (std::isinf(a) || std::isinf(e)) return a == e;
  const double d = std::abs(a - e);
  return d <= t.abs || d <= t.rel * std::abs(e);
}

Tolerance read_tolerance(const YAML::Node& n, const Tolerance& fallback) {
  Tolerance t = fallback;
  if (n["abs"]) t.abs = n["abs"].as<double>();
  if (n["rel"]) t.rel = n["rel"].as<double>();
  return t;
}

// Tolerance for a dotted key: the longest prefix (by '.' or '[' boundary) listed, else default.
Tolerance tolerance_for(const std::string& key, const std::map<std::string, Tolerance>& tols,
                        const Tolerance& def) {
  std::string best;
  for (const auto& [k, t] : tols) {
    if (key == k || (key.size() > k.size() && key.compare(0, k.size(), k) == 0 &&
                     (key[k.size()] == '.' || key[k.size()] == '['))) {
      if (k.size() > best.size()) best = k;
    }
  }
  return best.empty() ? def : tols.at(best);
}

void flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) flatten(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), out);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) flatten(n[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    out[prefix] = n.IsNull() ? std::string("~") : n.Scalar();
  }
}

int compare_yaml(const fs::path& actual, const fs::path& expected, const YAML::Node& tol_node) {
  std::map<std::string, std::string> a, e;
  try {
    flatten(YAML::LoadFile(actual.string()), "", a);
    flatten(YAML::LoadFile(expected.string()), "", e);
  } catch (const YAML::Exception& ex) {
    std::cerr << "  cannot parse YAML: " << ex.what() << '\n';
    return 1;
  }
  Tolerance def{1e-12, 1e-12};
  std::map<std::string, Tolerance> tols;
  if (tol_node && tol_node.IsMap()) {
    for (const auto& kv : tol_node) {
      if (kv.first.Scalar() == "default") def = read_tolerance(kv.second, def);
    }
    for (const auto& kv : tol_node) {
      if (kv.first.Scalar() != "default") tols[kv.first.Scalar()] = read_tolerance(kv.second, def);
    }
  }
  int failures = 0;
  for (const auto& [k, ev] : e) {
    const auto it = a.find(k);
    if (it == a.end()) {
      std::cerr << "  missing key " << k << '\n';
      ++failures;
      continue;
    }
    double x = 0, y = 0;
    if (as_number(it->second, x) && as_number(ev, y)) {
      const Tolerance t = tolerance_for(k, tols, def);
      if (!numbers_match(x, y, t)) {
        std::cerr << "  " << k << ": " << it->second << " != expected " << ev << " (abs " << t.abs
                  << ", rel " << t.rel << ")\n";
        ++failures;
      }
    } else if (it->second != ev) {
      std::cerr << "  " << k << ": '" << it->second << "' != expected '" << ev << "'\n";
      ++failures;
    }
  }
  for (const auto& [k, av] : a) {
    if (!e.count(k)) {
      std::cerr << "  new key " << k << " (bless the case if intended)\n";
      ++failures;
    }
  }
  return failures;
}

std::vector<std::vector<std::string>> read_csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

int compare_csv(const fs::path& actual, const fs::path& expected, const YAML::Node& tol_node) {
  const auto a = read_csv_rows(actual), e = read_csv_rows(expected);
  if (a.empty() || e.empty() || a[0] != e[0]) {
    std::cerr << "  CSV headers differ\n";
    return 1;
  }
  if (a.size() != e.size()) {
    std::cerr << "  CSV has " << a.size() - 1 << " rows, expected " << e.size() - 1 << '\n';
    return 1;
  }
  Tolerance def{1e-12, 1e-12};
  std::map<std::string, Tolerance> tols;
  if (tol_node && tol_node.IsMap()) {
    if (tol_node["default"]) def = read_tolerance(tol_node["default"], def);
    for (const auto& kv : tol_node)
      if (kv.first.Scalar() != "default") tols[kv.first.Scalar()] = read_tolerance(kv.second, def);
  }
  int failures = 0;
  for (std::size_t r = 1; r < e.size(); ++r) {
    if (a[r].size() != e[r].size()) {
      std::cerr << "  row " << r << ": cell count differs\n";
      ++failures;
      continue;
    }
    for (std::size_t c = 0; c < e[r].size(); ++c) {
      const std::string& col = c < e[0].size() ? e[0][c] : std::string("?");
      double x = 0, y = 0;
      const bool ok = (as_number(a[r][c], x) && as_number(e[r][c], y))
                          ? numbers_match(x, y, tols.count(col) ? tols[col] : def)
                          : a[r][c] == e[r][c];
      if (!ok) {
        if (failures < 20) std::cerr << "  row " << r << " " << col << ": " << a[r][c] << " != " << e[r][c] << '\n';
        ++failures;
      }
    }
  }
  return failures;
}

int run_case(const Paths& p, bool bless) {
  const YAML::Node spec = YAML::LoadFile((p.case_dir / "case.yaml").string());
  fs::remove_all(p.out_dir);
  fs::create_directories(p.out_dir);
  std::vector<std::string> argv = {(p.bin_dir / spec["tool"].as<std::string>()).string()};
  for (const auto& a : spec["args"]) argv.push_back(substitute(a.as<std::string>(), p));
  const fs::path out = spec["stdout"] ? p.out_dir / spec["stdout"].as<std::string>() : p.out_dir / "stdout.txt";
  const fs::path err = p.out_dir / "stderr.txt";
  const int rc = run(argv, out, err);
  int failures = 0;
  const int want_rc = spec["exit_code"] ? spec["exit_code"].as<int>() : 0;
  if (rc != want_rc) {
    std::cerr << "exit code " << rc << ", expected " << want_rc << "\nstderr:\n" << slurp(err);
    ++failures;
  }
  if (spec["stderr_regex"]) {
    const std::string text = slurp(err);
    if (!std::regex_search(text, std::regex(spec["stderr_regex"].as<std::string>()))) {
      std::cerr << "stderr does not match '" << spec["stderr_regex"].as<std::string>() << "':\n" << text;
      ++failures;
    }
  }
  for (const auto& name : spec["absent"]) {
    if (fs::exists(p.out_dir / name.as<std::string>())) {
      std::cerr << "file should not exist: " << name.as<std::string>() << '\n';
      ++failures;
    }
  }
  for (const auto& o : spec["outputs"]) {
    const fs::path actual = p.out_dir / o["actual"].as<std::string>();
    const fs::path expected = p.case_dir / o["expected"].as<std::string>();
    const std::string how = o["compare"] ? o["compare"].as<std::string>() : "exact";
    if (!fs::exists(actual)) {
      std::cerr << "missing output " << actual << '\n';
      ++failures;
      continue;
    }
    if (bless) {
      if (fs::exists(expected)) {
        const std::string cmd = "diff -u '" + expected.string() + "' '" + actual.string() + "'";
        std::cout << "--- " << expected.filename().string() << '\n' << std::flush;
        if (std::system(cmd.c_str()) == 0) std::cout << "(no change)\n";
      } else {
        std::cout << "new expected file " << expected << '\n';
      }
      fs::copy_file(actual, expected, fs::copy_options::overwrite_existing);
      continue;
    }
    if (!fs::exists(expected)) {
      std::cerr << "no expected output " << expected << ": run scripts/bless-golden "
                << p.case_dir.filename().string() << " after checking " << actual << '\n';
      ++failures;
      continue;
    }
    int f = 0;
    if (how == "yaml") f = compare_yaml(actual, expected, o["tolerance"]);
    else if (how == "csv") f = compare_csv(actual, expected, o["tolerance"]);
    else f = slurp(actual) == slurp(expected) ? 0 : 1;
    if (f) std::cerr << o["actual"].as<std::string>() << ": " << f << " difference(s) from " << expected << '\n';
    failures += f;
  }
  if (failures == 0) std::cout << p.case_dir.filename().string() << ": ok\n";
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Paths p;
  bool bless = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::cerr << a << " needs a value\n"; std::exit(2); }
      return argv[++i];
    };
    if (a == "--case") p.case_dir = next();
    else if (a == "--bin") p.bin_dir = next();
    else if (a == "--shared") p.shared_dir = next();
    else if (a == "--data") p.data_dir = next();
    else if (a == "--out") p.out_dir = next();
    else if (a == "--bless") bless = true;
    else { std::cerr << "golden_runner: unknown argument " << a << '\n'; return 2; }
  }
  if (p.case_dir.empty() || p.bin_dir.empty() || p.out_dir.empty()) {
    std::cerr << "usage: golden_runner --case DIR --bin DIR --out DIR [--shared DIR] [--data DIR] [--bless]\n";
    return 2;
  }
  try {
    return run_case(p, bless);
  } catch (const std::exception& e) {
    std::cerr << "golden_runner: " << e.what() << '\n';
    return 2;
  }
}
