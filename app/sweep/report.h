#pragma once
// The results of a sweep: one row per point (its axis values, the chosen metrics read
// from its stats JSON, whether its image equals the first point's, its status and host
// time), as
// CSV, as a Markdown table, and as an SVG line plot of one metric against the first axis
// (one line per combination of the other axes).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stats_keys.h"
#include "sweep/plan.h"

namespace transray::app::sweep {

// The default metric columns: what an architect compares first.  Keys a document lacks
// (a native run has no simulated_seconds) are left blank.
const std::vector<std::string>& default_metrics();

// Metrics measured on the host (its timers, memory and build) vary run to run: see
// app::host_measured (stats_keys.h); every other key repeats exactly.
using app::host_measured;

// A dotted path into a stats document ("rays.total"), as text; "" if absent.
std::string metric_text(const nlohmann::json& doc, const std::string& path);

struct Row {
  Point point;
  std::vector<std::string> metrics;  // one per metric, "" if absent
  std::string status = "ok";         // "ok", or "exit N: <the point's first error line>"
  std::string image;                 // "same" or "differs" (against the first point that ran)
  std::string native;                // --check-native: "same", or what differs from the native run
  std::string vs_base, elasticity;   // one at a time: the sensitivity metric against the base point (sweep/sensitivity.h)
  double host_seconds = 0;           // wall time of the point's process (the least, with --repeat)
};

// One run of a point: its exit status (-1: it never ran), wall time, stats document, and
// for a failed run the first line of its output.
struct Run {
  int status = -1;
  double wall = 0;
  nlohmann::json doc;
  std::string first_line;
};

// The row of a point run once or more (--repeat): the first failed run's status; else
// the host-measured metrics from the fastest run (least host_seconds, else wall time)
// and every other metric from the first run, which the others must repeat ("differs
// across repeats: KEY"); the least wall time.  The image columns are left to the caller.
Row row_of_runs(const Point& point, const std::vector<Run>& runs, const std::vector<std::string>& metrics);

struct Table {
  std::vector<Axis> axes;
  std::vector<std::string> metrics;
  std::vector<Row> rows;
  bool native_column = false;  // --check-native
  // --one-at-a-time: rows[0] is the base point, and two columns say how far each point
  // moved this metric from it (its ratio and elasticity).
  std::string sensitivity_metric;
};

std::string to_csv(const Table& t);
std::string to_markdown(const Table& t);
// `metric` must be one of t.metrics; rows whose value is blank or not a number are left out.
std::string to_svg(const Table& t, const std::string& metric);

}  // namespace transray::app::sweep
