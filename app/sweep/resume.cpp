#include "sweep/resume.h"

#include <signal.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace transray::app::sweep {

namespace fs = std::filesystem;

namespace {

constexpr const char* plan_name = "sweep-plan.json";
constexpr const char* finished_name = "finished.txt";
constexpr const char* partial_infix = ".partial-";

std::string read_all(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// FNV-1a: a change of any byte changes it; nothing here needs a cryptographic hash.
std::string content_hash(const fs::path& p) {
  const std::string bytes = read_all(p);
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

bool under(const std::string& arg, const std::string& folder) {
  return arg.size() > folder.size() && arg.compare(0, folder.size(), folder) == 0 && arg[folder.size()] == '/';
}

// The sweep that made out.partial-PID still runs: the process exists and is a sweep.
bool still_running(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  const std::string cmdline = read_all("/proc/" + std::to_string(pid) + "/cmdline");
  return cmdline.find("sweep") != std::string::npos;
}

// What differs between two plans, said to the user.
std::string difference(const nlohmann::json& was, const nlohmann::json& now) {
  if (was.value("jobs", nlohmann::json()) != now["jobs"])
    return "its runs differ from this sweep's (other axes, values or render options)";
  std::string d;
  for (const auto& [file, hash] : now["files"].items())
    if (!was["files"].contains(file) || was["files"][file] != hash)
      d += (d.empty() ? "" : ", ") + file + " changed since";
  return d.empty() ? "its plan differs" : d;
}

}  // namespace

std::string plan_record(const std::vector<Job>& work, const fs::path& folder, const std::vector<std::string>& labels,
                        const std::vector<std::string>& inputs) {
  const std::string f = folder.string();
  nlohmann::json jobs = nlohmann::json::array(), files = nlohmann::json::object();
  for (const Job& j : work) {
    nlohmann::json argv = nlohmann::json::array();
    for (const std::string& a : j.argv) {
      if (under(a, f)) {
        argv.push_back("@" + a.substr(f.size()));
        continue;
      }
      argv.push_back(a);
      std::error_code ec;
      if (!files.contains(a) && fs::is_regular_file(a, ec)) files[a] = content_hash(a);
    }
    jobs.push_back(std::move(argv));
  }
  for (const std::string& a : inputs) {
    std::error_code ec;
    if (!files.contains(a) && fs::is_regular_file(a, ec)) files[a] = content_hash(a);
  }
  nlohmann::json record{{"format", 1}, {"jobs", jobs}, {"files", files}};
  if (!labels.empty()) record["labels"] = labels;
  return record.dump(1) + "\n";
}

void write_plan(const fs::path& folder, const std::string& record) {
  std::ofstream os(folder / plan_name, std::ios::binary | std::ios::trunc);
  os << record;
  if (!os) throw std::runtime_error("cannot write " + (folder / plan_name).string());
}

void record_finished(const fs::path& folder, std::size_t job, int status, double wall) {
  std::ofstream os(folder / finished_name, std::ios::app);
  os << job << ' ' << status << ' ' << wall << '\n';
  if (!os) throw std::runtime_error("cannot write " + (folder / finished_name).string());
}

std::size_t finished_runs(const fs::path& folder) {
  std::ifstream is(folder / finished_name);
  std::size_t n = 0;
  for (std::string line; std::getline(is, line);) ++n;
  return n;
}

void finish_record(const fs::path& folder) {
  std::error_code ec;
  fs::remove(folder / finished_name, ec);
}

std::optional<Earlier> find_earlier(const fs::path& out, const std::string& record, const std::vector<Job>& work,
                                    const fs::path& folder, std::vector<std::string>& notes) {
  const nlohmann::json now = nlohmann::json::parse(record);
  const std::string prefix = out.filename().string() + partial_infix;
  std::optional<Earlier> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || entry.path() == folder || !entry.is_directory()) continue;
    const std::string pid_text = name.substr(prefix.size());
    const bool numeric = !pid_text.empty() && pid_text.size() <= 10 &&
                         pid_text.find_first_not_of("0123456789") == std::string::npos;
    const long pid = numeric ? std::stol(pid_text) : -1;
    const std::string shown = entry.path().string();
    if (still_running(pid)) {
      notes.push_back(shown + ": the sweep working there is still running (pid " + pid_text + ")");
      continue;
    }
    nlohmann::json was;
    try {
      was = nlohmann::json::parse(read_all(entry.path() / plan_name));
    } catch (const std::exception&) {
      notes.push_back(shown + ": it has no readable " + plan_name + " (not a sweep's, or made before --resume)");
      continue;
    }
    if (was != now) {
      notes.push_back(shown + ": " + difference(was, now));
      continue;
    }
    Earlier e{entry.path(), {}};
    std::istringstream lines(read_all(entry.path() / finished_name));
    std::size_t job = 0;
    int status = 0;
    double wall = 0;
    const std::string old = entry.path().string(), f = folder.string();
    while (lines >> job >> status >> wall) {
      if (status != 0 || job >= work.size()) continue;
      // A run counts as finished only with every output it was to write there.
      bool complete = true;
      for (const std::string& a : work[job].argv)
        if (under(a, f)) complete = complete && fs::exists(old + a.substr(f.size()), ec);
      if (complete) e.finished[job] = wall;
    }
    // Two interrupted sweeps of one plan: the one with more runs done is taken.
    if (found && e.finished.size() <= found->finished.size()) {
      notes.push_back(shown + ": left as it is (another interrupted sweep of this plan has more runs done)");
      continue;
    }
    if (found)
      notes.push_back(found->folder.string() +
                      ": left as it is (another interrupted sweep of this plan has more runs done)");
    found = std::move(e);
  }
  return found;
}

}  // namespace transray::app::sweep
