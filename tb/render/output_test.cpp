// A render's outputs as one unit (render/output.h): the staged files go in place all or
// none, whichever rename fails, and what was there before is kept when they do not.
#define BOOST_TEST_MODULE render_output
#include <boost/test/unit_test.hpp>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "render/output.h"

namespace fs = std::filesystem;
using transray::render::detail::commit_all;

namespace {

// A fresh folder for one case, removed at the end.
struct Folder {
  fs::path dir;
  explicit Folder(const std::string& name)
      : dir(fs::temp_directory_path() / ("transray_output_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string at(const std::string& f) const { return (dir / f).string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  }
};

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
std::string get(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(is), {});
}

// std::filesystem::rename that fails on call `fail_at` (1-based; 0: never), and on the
// one after it too if `then_too`, and counts calls.
struct FailingRename {
  int fail_at = 0;
  bool then_too = false;
  int calls = 0;
  void operator()(const std::string& from, const std::string& to, std::error_code& ec) {
    ++calls;
    if (calls == fail_at || (then_too && calls == fail_at + 1)) {
      ec = std::make_error_code(std::errc::permission_denied);
      return;
    }
    fs::rename(from, to, ec);
  }
};

// The image, the stats and a timeline staged over older files of the same names.
std::vector<std::pair<std::string, std::string>> stage_over_old(const Folder& f) {
  put(f.at("a.png"), "old image");
  put(f.at("a.json"), "old stats");
  std::vector<std::pair<std::string, std::string>> staged;
  for (const char* n : {"a.png", "a.json", "a.csv"}) {
    put(f.at(std::string(n) + ".tmp"), std::string("new ") + n);
    staged.emplace_back(f.at(std::string(n) + ".tmp"), f.at(n));
  }
  return staged;
}

}  // namespace

BOOST_AUTO_TEST_CASE(all_in_place_and_nothing_left_over) {
  Folder f("all");
  const auto staged = stage_over_old(f);
  FailingRename r;
  commit_all(staged, std::ref(r));
  BOOST_TEST(get(f.at("a.png")) == "new a.png");
  BOOST_TEST(get(f.at("a.json")) == "new a.json");
  BOOST_TEST(get(f.at("a.csv")) == "new a.csv");
  BOOST_TEST((f.names() == std::vector<std::string>{"a.csv", "a.json", "a.png"}));
}

// Every rename in turn fails: each time, the folder is as it was before the call (old
// image, old stats, no timeline), with no temporary or moved-aside file left, and the
// error names the target.
BOOST_AUTO_TEST_CASE(a_failed_rename_anywhere_leaves_what_was_there) {
  // Renames in order: a.csv (new), a.json aside, a.json (new), a.png aside, a.png (new).
  for (int k = 1; k <= 5; ++k) {
    BOOST_TEST_CONTEXT("failing rename " << k) {
      Folder f("fail" + std::to_string(k));
      const auto staged = stage_over_old(f);
      FailingRename r{k};
      std::string what;
      try {
        commit_all(staged, std::ref(r));
      } catch (const std::runtime_error& e) {
        what = e.what();
      }
      BOOST_TEST(what.find("cannot write") != std::string::npos, what);
      BOOST_TEST(get(f.at("a.png")) == "old image");
      BOOST_TEST(get(f.at("a.json")) == "old stats");
      BOOST_TEST((f.names() == std::vector<std::string>{"a.json", "a.png"}));
    }
  }
}

// The new image cannot take the old one's place, and the old one cannot be put back
// either: the error says where the old one is, and it is there, whole.
BOOST_AUTO_TEST_CASE(an_old_file_that_cannot_go_back_is_named) {
  Folder f("named");
  const auto staged = stage_over_old(f);
  FailingRename r{5, true};  // a.png's new file, then putting its old one back
  std::string what;
  try {
    commit_all(staged, std::ref(r));
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  const std::string backup = f.at("a.png") + ".old." + std::to_string(::getpid());
  BOOST_TEST(what.find("its previous contents are in " + backup) != std::string::npos, what);
  BOOST_TEST(get(backup) == "old image");
  BOOST_TEST(get(f.at("a.json")) == "old stats");
  BOOST_TEST(!fs::exists(f.at("a.csv")));
}
