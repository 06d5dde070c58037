#pragma once
// What lets an interrupted sweep be continued (`transray sweep ... --resume`).  A sweep
// works in DIR.partial-PID and moves it to DIR only at the end, so a sweep stopped on the
// way (Ctrl-C, a killed session) leaves that folder behind.  It holds the sweep's plan
// (sweep-plan.json) and a line for each run that finished well (finished.txt).  A later
// sweep with the same plan takes the folder over and runs only the rest.
//
// The same plan means the same results: the same runs' command lines (with the working
// folder written as @), and the same contents of every file those command lines name
// (the transray executable, the scenes, the machine description).  A run that finished
// with exit 0 is taken as it is; a failed or unfinished run is run again.
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sweep/runner.h"

namespace transray::app::sweep {

// The plan of `work` whose output paths lie under `folder`, as the JSON text the
// working folder keeps; `labels` (one a run, "grid=2x2 spp=1") go with it, for readers
// of a finished sweep's folder (transray compare names its points by them).  Every file
// a run names is hashed, and so is each of `inputs` (files the runs read without naming
// them: the machine files a machine file extends).
std::string plan_record(const std::vector<Job>& work, const std::filesystem::path& folder,
                        const std::vector<std::string>& labels = {}, const std::vector<std::string>& inputs = {});

// Writes the plan into a working folder (sweep-plan.json).
void write_plan(const std::filesystem::path& folder, const std::string& record);

// Notes that run `job` ended with `status` after `wall` seconds (finished.txt); only
// runs with status 0 are taken by a resumed sweep.
void record_finished(const std::filesystem::path& folder, std::size_t job, int status, double wall);
// How many runs record_finished noted in a working folder.
std::size_t finished_runs(const std::filesystem::path& folder);
// Removes what only a resumed sweep reads (the plan stays: every run's command line).
void finish_record(const std::filesystem::path& folder);

// An interrupted sweep's working folder and the runs that finished well there (job ->
// wall seconds).
struct Earlier {
  std::filesystem::path folder;
  std::map<std::size_t, double> finished;
};

// The working folders left beside `out` (out.partial-PID) whose sweep is no longer
// running, and among them the one with plan `record`.  Every folder that is not taken
// adds a line to `notes` saying why (another plan: what differs; still running).
// `work` (with paths under `folder`) says which outputs a finished run must have left.
std::optional<Earlier> find_earlier(const std::filesystem::path& out, const std::string& record,
                                    const std::vector<Job>& work, const std::filesystem::path& folder,
                                    std::vector<std::string>& notes);

}  // namespace transray::app::sweep
