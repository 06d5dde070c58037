// `transray compare A.json B.json`: what moved between two runs.  Compares two statistics
// documents (render --stats; a sweep's points/NNN.json) key by key and prints each value
// that differs, leaving out what the host measures (its times, memory and build) unless
// --host.  Exit 0 when every compared value is equal, 1 when some differ, 2 for bad
// input (an unreadable or malformed file, named with line and column).  A regression
// check against a kept document: `transray compare golden.json new.json`.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "compare/stats_diff.h"

namespace {

using transray::app::compare::describe;
using transray::app::compare::diff_stats;
using transray::app::compare::DiffOptions;

// The document at `path`; throws std::runtime_error "PATH:LINE:COLUMN: why".
nlohmann::json load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string why = e.what();
    const auto p = why.find(": ", why.find("parse error"));
    if (p != std::string::npos) why = why.substr(p + 2);
    throw std::runtime_error(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                             ": malformed JSON: " + why);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": malformed JSON: " + e.what());
  }
}

int run_compare(int argc, char** argv) {
  CLI::App app{"Compare two statistics documents key by key: what moved between two runs", argv[0]};
  std::string a_path, b_path;
  DiffOptions o;
  bool quiet = false;
  app.add_option("A", a_path, "the first stats JSON (render --stats)")->required();
  app.add_option("B", b_path, "the second")->required();
  app.add_option("--only", o.only,
                 "compare just the keys this glob matches (repeatable), e.g. --only 'rays.*' --only intersection_tests");
  app.add_option("--ignore", o.ignore,
                 "a glob of dotted keys to leave out (repeatable; array elements are numbered: "
                 "'workers.*.scheduler.*', 'links.each.*')");
  app.add_flag("--host", o.host,
               "compare the host-measured keys too (host_seconds, setup_seconds, trace_seconds, host_memory.*, "
               "build.*, ...), left out by default: they differ between two runs of the same frame");
  app.add_option("--tolerance", o.tolerance, "numbers within this relative difference count as equal (default 0: exact)")
      ->check(CLI::Range(0.0, 1e300));
  app.add_flag("--common", o.common, "leave out the keys only one document has (documents of two versions)");
  app.add_flag("-q,--quiet", quiet, "print only the summary line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  nlohmann::json a, b;
  try {
    a = load(a_path);
    b = load(b_path);
  } catch (const std::exception& e) {
    std::cerr << "transray compare: " << e.what() << "\n";
    return 2;
  }
  const auto r = diff_stats(a, b, o);
  if (!quiet)
    for (const auto& d : r.differences) std::cout << describe(d) << "\n";
  std::string why;  // what was left out
  if (!o.host) why = "the host-measured keys (--host compares them)";
  if (!o.only.empty()) why += std::string(why.empty() ? "" : ", ") + "not --only";
  if (!o.ignore.empty()) why += std::string(why.empty() ? "" : ", ") + "--ignore";
  if (o.common) why += std::string(why.empty() ? "" : ", ") + "keys in one document only";
  std::cout << (r.differences.empty() ? "same: " : std::to_string(r.differences.size()) + " of ") << r.compared
            << " values" << (r.differences.empty() ? " equal" : " differ") << "; " << r.left_out << " left out"
            << (why.empty() ? "" : ": " + why) << "\n";
  return r.differences.empty() ? 0 : 1;
}

const transray::app::RegisterCommand reg{"compare", "compare two stats documents key by key (exit 1 if they differ)",
                                         &run_compare};

}  // namespace
