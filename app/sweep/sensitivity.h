#pragma once
// A one-at-a-time sweep's answer (`transray sweep --one-at-a-time`): how far each factor
// moves a metric from the base point, and its elasticity, e = ln(m / m0) / ln(v / v0):
// the metric's relative change over the factor's (1: the metric is proportional to the
// factor; 0: it does not depend on it).  Ranking the factors by it says which figures a
// result depends on, and so which unconfirmed ones most need confirming.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sweep/report.h"

namespace transray::app::sweep {

// The value at a dotted path of a JSON document ("machine.lbu.poll_seconds"), or null.
const nlohmann::json* value_at(const nlohmann::json& doc, const std::string& dotted);

// The value of axis `a` that a stats document says the run used: machine.<field> for a
// machine field (a shorthand's one field: link-rate is link.rate), else the top-level
// key of a render option (spp, depth); nullopt if absent, not a number, or the axis
// sets more than one field (grid).
std::optional<double> factor_value(const nlohmann::json& doc, const Axis& a);

struct Sensitivity {
  std::string ratio;       // m / m0, "" if either is not a positive number
  std::string elasticity;  // "" as well if the factor did not change or is not a positive number
};
Sensitivity sensitivity(double m0, double m, std::optional<double> v0, std::optional<double> v);

// Sets t.sensitivity_metric and each row's vs_base and elasticity for `metric` (one of
// t.metrics) against rows[0], the base point; docs[i] is row i's stats document (null if
// it has none), where the factor's value is read (factor_value).
void fill_sensitivity(Table& t, const std::string& metric, const std::vector<const nlohmann::json*>& docs);

// Each factor's points (one-at-a-time rows but the base) and their change of `metric`
// against the base point in per cent, the factors ordered by their largest change (ties
// in their order on the command line), each factor's points in theirs.
struct PointChange {
  std::string label;       // point_label: "t800.cycles.single.fp_mul=24"
  std::string value;       // the factor's (first axis's) value
  double change;           // per cent against the base
  std::string elasticity;  // as the row has it ("" if unknown)
};
struct FactorChanges {
  std::string name;  // the factor's first axis
  std::vector<PointChange> points;
  double largest;    // the largest |change| of its points
};
std::vector<FactorChanges> ranked_changes(const Table& t, const std::string& metric);
// The ranking as text, a line a factor ("fp_mul  6: -12.82 % (elasticity 0.198)  24: ...").
std::string ranking_text(const Table& t, const std::string& metric);

// A tornado plot of `metric` (one of t.metrics): one bar a point, its change against the
// base point in per cent, the factors ordered by their largest change.
std::string to_tornado_svg(const Table& t, const std::string& metric);

}  // namespace transray::app::sweep
