// SPDX-License-Identifier: MIT
// Merging a sweep's shards: the checks, cases.jsonl, summary.md and the plots (sweep.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "feel.hpp"
#include "stability.hpp"
#include "sweep.hpp"

namespace exo::study {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The metrics the summary ranks, as named in the case lines.
const char* const kSummaryMetrics[] = {"ise", "rms_force", "peak_force", "chatter", "vibration_nm"};
constexpr std::size_t kMetricCount = 5;
constexpr std::size_t kPeakForce = 2;

struct Header {
  std::string file;
  std::string sweep, fingerprint;
  std::size_t count = 0, shard = 0, shards = 0;
  std::vector<std::string> controllers, parameters;
  LawOptions law;  // `sweep --inertia-factor`, `--force-cutoff-hz`, `--no-passivity-layer`, ...
};

struct RunRecord {
  std::array<double, kMetricCount> metric{};  // +inf: the run diverged
  bool finite = true;
  std::string trip_cause;  // empty: no trip
};

struct CaseRecord {
  std::string line;
  std::string where;  // FILE:LINE
  std::string scenario;
  std::vector<double> parameters;
  std::vector<RunRecord> runs;
  bool present = false;
};

// Field access that names the file and line of a bad shard.
class LineReader {
 public:
  LineReader(std::string where, const std::string& text) : where_(std::move(where)) {
    try {
      value_ = json::parse(text);
    } catch (const json::parse_error& error) {
      Fail(std::string("not JSON (") + error.what() + ")");
    }
    if (!value_.is_object()) Fail("not a JSON object");
  }
  [[noreturn]] void Fail(const std::string& message) const {
    throw SweepError(where_ + ": " + message);
  }
  const json& Field(const json& object, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(std::string("no '") + key + "'");
    return *it;
  }
  std::string String(const json& object, const char* key) const {
    const json& v = Field(object, key);
    if (!v.is_string()) Fail(std::string("'") + key + "' must be a string");
    return v.get<std::string>();
  }
  std::size_t Count(const json& object, const char* key) const {
    const json& v = Field(object, key);
    if (!v.is_number_unsigned()) Fail(std::string("'") + key + "' must be a non-negative integer");
    return v.get<std::size_t>();
  }
  double NumberOrInf(const json& object, const char* key) const {  // null: diverged
    const json& v = Field(object, key);
    if (v.is_null()) return kInf;
    if (!v.is_number()) Fail(std::string("'") + key + "' must be a number or null");
    return v.get<double>();
  }
  std::vector<std::string> Strings(const json& object, const char* key) const {
    const json& v = Field(object, key);
    if (!v.is_array()) Fail(std::string("'") + key + "' must be an array");
    std::vector<std::string> out;
    for (const json& item : v) {
      if (!item.is_string()) Fail(std::string("'") + key + "' must hold strings");
      out.push_back(item.get<std::string>());
    }
    return out;
  }
  const json& value() const { return value_; }

 private:
  std::string where_;
  json value_;
};

Header ReadHeader(const std::string& file, const std::string& text) {
  const LineReader r(file + ":1", text);
  Header h;
  h.file = file;
  h.sweep = r.String(r.value(), "sweep");
  h.fingerprint = r.String(r.value(), "fingerprint");
  h.count = r.Count(r.value(), "count");
  h.shard = r.Count(r.value(), "shard");
  h.shards = r.Count(r.value(), "shards");
  h.controllers = r.Strings(r.value(), "controllers");
  h.parameters = r.Strings(r.value(), "parameters");
  // The law's options, within the ranges `sweep` accepts them in.
  const auto option = [&](const char* key, int highest, double* into) {
    if (!r.value().contains(key)) return;
    const json& value = r.value()[key];
    if (!value.is_number() || !(value.get<double>() >= 0 && value.get<double>() <= highest)) {
      r.Fail(std::string("'") + key + "' must be a number within [0, " + std::to_string(highest) +
             "]");
    }
    *into = value.get<double>();
  };
  option("inertia_factor", 10, &h.law.inertia_factor);
  option("force_cutoff_hz", 400, &h.law.force_cutoff_hz);
  const auto flag = [&](const char* key, bool* into) {
    if (!r.value().contains(key)) return;
    if (!r.value()[key].is_boolean()) r.Fail(std::string("'") + key + "' must be a boolean");
    *into = r.value()[key].get<bool>();
  };
  flag("passivity_layer", &h.law.passivity_layer);
  flag("oscillation_monitor", &h.law.oscillation_monitor);
  if (h.shards == 0 || h.shard >= h.shards) r.Fail("shard must be below shards");
  if (h.count == 0 || h.controllers.empty()) r.Fail("a sweep header needs cases and controllers");
  return h;
}

void CheckSameSweep(const Header& first, const Header& h) {
  const auto differ = [&](const char* what) {
    throw SweepError(h.file + ":1: " + what + " differs from " + first.file +
                     "'s: the shards are not of one sweep (sweep '" + first.sweep +
                     "', fingerprint " + first.fingerprint + ")");
  };
  if (h.sweep != first.sweep) differ("the sweep's name");
  if (h.fingerprint != first.fingerprint) differ("the fingerprint (sweep or scenario files)");
  if (h.count != first.count) differ("the case count");
  if (h.shards != first.shards) differ("the shard count");
  if (h.controllers != first.controllers) differ("the controller list");
  if (h.parameters != first.parameters) differ("the parameter list");
  if (h.law.inertia_factor != first.law.inertia_factor) differ("the inertia_factor");
  if (h.law.force_cutoff_hz != first.law.force_cutoff_hz) differ("the force_cutoff_hz");
  if (h.law.passivity_layer != first.law.passivity_layer) differ("the passivity layer");
  if (h.law.oscillation_monitor != first.law.oscillation_monitor) differ("the oscillation monitor");
}

CaseRecord ReadCase(const Header& h, const std::string& where, const std::string& text,
                    std::size_t* index) {
  const LineReader r(where, text);
  const json& v = r.value();
  *index = r.Count(v, "case");
  if (*index >= h.count) {
    r.Fail("case " + std::to_string(*index) + " is outside the sweep's " + std::to_string(h.count) +
           " cases");
  }
  if (*index % h.shards != h.shard) {
    r.Fail("case " + std::to_string(*index) + " does not belong to shard " +
           std::to_string(h.shard) + " of " + std::to_string(h.shards));
  }
  CaseRecord c;
  c.line = text;
  c.where = where;
  c.present = true;
  c.scenario = r.String(v, "scenario");
  const json& parameters = r.Field(v, "parameters");
  if (!parameters.is_object() || parameters.size() != h.parameters.size()) {
    r.Fail("'parameters' must hold exactly the header's parameters");
  }
  for (const std::string& name : h.parameters) {
    c.parameters.push_back(r.NumberOrInf(parameters, name.c_str()));
  }
  const json& runs = r.Field(v, "runs");
  if (!runs.is_array() || runs.size() != h.controllers.size()) {
    r.Fail("'runs' must hold one run per controller of the header");
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const json& run = runs[k];
    if (!run.is_object() || r.String(run, "controller") != h.controllers[k]) {
      r.Fail("run " + std::to_string(k) + " must be controller '" + h.controllers[k] + "'");
    }
    RunRecord record;
    for (std::size_t m = 0; m < kMetricCount; ++m) {
      record.metric[m] = r.NumberOrInf(run, kSummaryMetrics[m]);
    }
    const json& finite = r.Field(run, "finite");
    if (!finite.is_boolean()) r.Fail("'finite' must be true or false");
    record.finite = finite.get<bool>();
    const json& trip = r.Field(run, "trip");
    if (trip.is_object()) {
      record.trip_cause = r.String(trip, "cause");
    } else if (!trip.is_null()) {
      r.Fail("'trip' must be an object or null");
    }
    c.runs.push_back(record);
  }
  return c;
}

std::string Format(double v) {
  if (std::isinf(v)) return "diverged";
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// Percentile rank in (0, 1) of every case's value of one parameter; ties share their mean rank.
std::vector<double> PercentileRanks(const std::vector<double>& values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> rank(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && values[order[j + 1]] == values[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j);
    for (std::size_t k = i; k <= j; ++k) {
      rank[order[k]] = (mean_rank + 0.5) / static_cast<double>(n);
    }
    i = j + 1;
  }
  return rank;
}

struct ControllerSummary {
  std::array<std::vector<double>, kMetricCount> sorted;
  std::size_t trips = 0, diverged = 0;
  std::map<std::string, std::size_t> causes;
  std::vector<std::size_t> worst;       // case indices, worst peak force first
  std::vector<double> worst_mean_rank;  // per parameter
};

ControllerSummary Summarise(const std::vector<CaseRecord>& cases, std::size_t k,
                            const std::vector<std::vector<double>>& ranks) {
  ControllerSummary s;
  for (const CaseRecord& c : cases) {
    const RunRecord& r = c.runs[k];
    for (std::size_t m = 0; m < kMetricCount; ++m) s.sorted[m].push_back(r.metric[m]);
    if (!r.trip_cause.empty()) {
      ++s.trips;
      ++s.causes[r.trip_cause];
    }
    if (!r.finite) ++s.diverged;
  }
  for (auto& v : s.sorted) std::sort(v.begin(), v.end());
  std::vector<std::size_t> order(cases.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cases[a].runs[k].metric[kPeakForce] > cases[b].runs[k].metric[kPeakForce];
  });
  const std::size_t worst = std::max<std::size_t>(1, (cases.size() + 19) / 20);
  s.worst.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(worst));
  for (const std::vector<double>& rank : ranks) {
    double sum = 0;
    for (const std::size_t i : s.worst) sum += rank[i];
    s.worst_mean_rank.push_back(sum / static_cast<double>(worst));
  }
  return s;
}

// "hand_stiffness_nm high (0.91), cuff_damping_nsm low (0.22)": the parameters whose mean
// percentile among the worst cases is furthest from the population's 0.5 (at least 0.15 away).
std::string SharedParameters(const Header& h, const ControllerSummary& s) {
  std::vector<std::size_t> order(h.parameters.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(s.worst_mean_rank[a] - 0.5) > std::abs(s.worst_mean_rank[b] - 0.5);
  });
  std::string text;
  int listed = 0;
  for (const std::size_t p : order) {
    const double rank = s.worst_mean_rank[p];
    if (std::abs(rank - 0.5) < 0.15 || listed == 4) break;
    char item[128];
    std::snprintf(item, sizeof item, "%s%s %s (%.2f)", listed > 0 ? ", " : "",
                  h.parameters[p].c_str(), rank > 0.5 ? "high" : "low", rank);
    text += item;
    ++listed;
  }
  return listed > 0 ? text : "no parameter stands out (every mean percentile within 0.15 of 0.5)";
}

void WriteSummary(const std::string& path, const Header& h, const std::vector<CaseRecord>& cases,
                  const std::vector<ControllerSummary>& summaries, bool plotted) {
  std::ofstream out(path);
  if (!out) throw SweepError(path + ": cannot write");
  out << "# Sweep " << h.sweep << ": " << h.count << " cases, " << h.controllers.size()
      << " controllers\n\n"
      << "Generated by `exo-study merge` (sweep fingerprint " << h.fingerprint;
  if (h.law.inertia_factor >= 0) {
    out << ", every law's inertia_factor " << Format(h.law.inertia_factor)
        << " by `--inertia-factor`";
  }
  if (h.law.force_cutoff_hz > 0) {
    out << ", every law's force low-pass at " << Format(h.law.force_cutoff_hz)
        << " Hz by `--force-cutoff-hz`";
  } else if (h.law.force_cutoff_hz == 0) {
    out << ", every law's force low-pass off by `--force-cutoff-hz 0`";
  }
  if (!h.law.passivity_layer) out << ", afitsmc without its passivity layer";
  if (!h.law.oscillation_monitor) out << ", afitsmc without its oscillation monitor";
  out << "). Every case runs with the device's limits; a run that trips is run again with the "
         "study's limits for its metrics, and the trip is counted. Each cell: median / p95 / "
         "worst over the cases; `diverged`: a run that went non-finite.\n\n"
      << "| controller | trips | diverged | ISE [N² m² s] | RMS \\|f_c\\| [N] | peak \\|f_c\\| [N] "
         "| chatter [N m/s] | vibration [N m] |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  const double n = static_cast<double>(cases.size());
  for (std::size_t k = 0; k < h.controllers.size(); ++k) {
    const ControllerSummary& s = summaries[k];
    char rate[64];
    std::snprintf(rate, sizeof rate, "%.1f %%", 100.0 * static_cast<double>(s.trips) / n);
    out << "| " << h.controllers[k] << " | " << rate << " | " << s.diverged;
    for (std::size_t m = 0; m < kMetricCount; ++m) {
      out << " | " << Format(Quantile(s.sorted[m], 0.5)) << " / "
          << Format(Quantile(s.sorted[m], 0.95)) << " / " << Format(s.sorted[m].back());
    }
    out << " |\n";
  }
  out << "\n## Trips with the device's limits\n\n";
  for (std::size_t k = 0; k < h.controllers.size(); ++k) {
    out << "- " << h.controllers[k] << ": ";
    if (summaries[k].causes.empty()) out << "none";
    bool first = true;
    for (const auto& [cause, count] : summaries[k].causes) {
      out << (first ? "" : ", ") << cause << " " << count;
      first = false;
    }
    out << "\n";
  }
  out << "\n## The worst cases\n\nBy peak cuff force, the worst 5 % of the cases ("
      << summaries[0].worst.size()
      << ") of each controller, and the parameters they share: the mean percentile of their "
         "values in the whole population (0.5: as any case; near 1: the worst cases have high "
         "values). Rerun one with `exo-study sweep --sweep FILE --case N --controller NAME --out "
         "DIR`.\n\n";
  std::map<std::string, std::size_t> population;
  for (const CaseRecord& c : cases) ++population[c.scenario];
  for (std::size_t k = 0; k < h.controllers.size(); ++k) {
    const ControllerSummary& s = summaries[k];
    const std::size_t w = s.worst.front();
    const CaseRecord& worst = cases[w];
    out << "- **" << h.controllers[k] << "**: worst case " << w << " (" << worst.scenario
        << ", peak " << Format(worst.runs[k].metric[kPeakForce]) << " N";
    for (std::size_t p = 0; p < h.parameters.size(); ++p) {
      out << ", " << h.parameters[p] << " " << Format(worst.parameters[p]);
    }
    out << "). Shared: " << SharedParameters(h, s);
    std::map<std::string, std::size_t> in_worst;
    for (const std::size_t i : s.worst) ++in_worst[cases[i].scenario];
    for (const auto& [scenario, count] : in_worst) {
      char share[128];
      std::snprintf(share, sizeof share, "; %s %.0f %% (of all cases %.0f %%)", scenario.c_str(),
                    100.0 * static_cast<double>(count) / static_cast<double>(s.worst.size()),
                    100.0 * static_cast<double>(population[scenario]) / n);
      out << share;
    }
    out << ".\n";
  }
  if (plotted) {
    out << "\n![peak cuff force](peak_force.png)\n\n![ISE](ise.png)\n\n"
        << "![what the worst cases share](worst_parameters.png)\n";
  }
}

bool WritePlots(const std::string& dir, const Header& h,
                const std::vector<ControllerSummary>& summaries) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) return false;
  const std::string data = dir + "/plot-data";
  std::filesystem::create_directories(data);
  // Distribution functions: one block per controller.
  for (const std::size_t m : {std::size_t{0}, kPeakForce}) {
    std::ofstream out(data + "/" + kSummaryMetrics[m] + ".dat");
    for (const ControllerSummary& s : summaries) {
      const std::vector<double>& v = s.sorted[m];
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (std::isfinite(v[i])) {
          out << v[i] << " " << static_cast<double>(i + 1) / static_cast<double>(v.size()) << "\n";
        }
      }
      out << "\n\n";
    }
  }
  {
    std::ofstream out(data + "/worst_parameters.dat");
    out << "parameter";
    for (const std::string& c : h.controllers) out << " " << c;
    out << "\n";
    for (std::size_t p = 0; p < h.parameters.size(); ++p) {
      out << h.parameters[p];
      for (const ControllerSummary& s : summaries) out << " " << s.worst_mean_rank[p] - 0.5;
      out << "\n";
    }
  }
  std::string titles;
  for (const std::string& c : h.controllers) titles += (titles.empty() ? "" : " ") + c;
  const std::string script = data + "/plots.gp";
  {
    std::ofstream gp(script);
    gp << "set terminal pngcairo size 1000,600 noenhanced\nset grid\nset key bottom right\n"
       << "titles = '" << titles << "'\nset logscale x\nset ylabel 'fraction of cases'\n"
       << "set output '" << dir << "/peak_force.png'\nset title '" << h.sweep
       << ": peak cuff force over the population'\nset xlabel 'peak |f_c| [N]'\n"
       << "plot for [i=0:" << h.controllers.size() - 1 << "] '" << data
       << "/peak_force.dat' index i using 1:2 with steps title word(titles, i + 1)\n"
       << "set output '" << dir << "/ise.png'\nset title '" << h.sweep
       << ": ISE over the population'\nset xlabel 'ISE [N^2 m^2 s]'\n"
       << "plot for [i=0:" << h.controllers.size() - 1 << "] '" << data
       << "/ise.dat' index i using 1:2 with steps title word(titles, i + 1)\n";
    if (!h.parameters.empty()) {
      gp << "unset logscale x\nset output '" << dir << "/worst_parameters.png'\nset title '"
         << h.sweep
         << ": mean percentile of the worst 5 % (by peak force) minus 0.5'\nset xlabel ''\n"
         << "set ylabel 'high values: > 0'\nset yrange [-0.5:0.5]\nset style data histogram\n"
         << "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
         << "set xtics rotate by -30\nset bmargin 7\nset rmargin 8\nset key top right\n"
         << "plot for [i=2:" << h.controllers.size() + 1 << "] '" << data
         << "/worst_parameters.dat' using i:xtic(1) title columnheader(i)\n";
    }
  }
  return std::system(("gnuplot '" + script + "'").c_str()) == 0;
}

}  // namespace

double Quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::nan("");
  const double h = (static_cast<double>(sorted.size()) - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  if (std::isinf(sorted[hi]) || std::isinf(sorted[lo])) return sorted[hi];
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

void MergeShards(const MergeOptions& options) {
  if (options.shard_paths.empty()) throw SweepError("merge: no shard files given");
  Header first;
  std::vector<CaseRecord> cases;
  std::vector<bool> shard_seen;
  for (std::size_t f = 0; f < options.shard_paths.size(); ++f) {
    const std::string& file = options.shard_paths[f];
    std::ifstream in(file);
    if (!in) throw SweepError(file + ": cannot open shard file");
    std::string line;
    if (!std::getline(in, line)) throw SweepError(file + ":1: empty shard file (no header)");
    const Header h = ReadHeader(file, line);
    if (f == 0) {
      first = h;
      cases.resize(h.count);
      shard_seen.assign(h.shards, false);
    } else {
      CheckSameSweep(first, h);
    }
    if (shard_seen[h.shard]) {
      throw SweepError(file + ":1: shard " + std::to_string(h.shard) + " of " +
                       std::to_string(h.shards) + " is given twice");
    }
    shard_seen[h.shard] = true;
    for (std::size_t number = 2; std::getline(in, line); ++number) {
      const std::string where = file + ":" + std::to_string(number);
      std::size_t index = 0;
      CaseRecord record = ReadCase(h, where, line, &index);
      if (cases[index].present) {
        throw SweepError("case " + std::to_string(index) + " appears twice: " + where + " and " +
                         cases[index].where);
      }
      cases[index] = std::move(record);
    }
  }
  std::vector<std::size_t> missing;
  std::map<std::size_t, std::size_t> missing_by_shard;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (!cases[i].present) {
      missing.push_back(i);
      ++missing_by_shard[i % first.shards];
    }
  }
  if (!missing.empty()) {
    std::string message = "missing " + std::to_string(missing.size()) + " of " +
                          std::to_string(first.count) + " cases (";
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) {
      message += (i > 0 ? ", " : "") + std::to_string(missing[i]);
    }
    message += missing.size() > 10 ? ", ...)" : ")";
    for (const auto& [shard, count] : missing_by_shard) {
      message += "; shard " + std::to_string(shard) + " of " + std::to_string(first.shards) + " (" +
                 ShardFileName(shard, first.shards) + ") lacks " + std::to_string(count);
    }
    throw SweepError(message + ": rerun those shards (scripts/sweep-local or sweep-slurm resume)");
  }
  std::filesystem::create_directories(options.out_dir);
  {
    const std::string path = options.out_dir + "/cases.jsonl";
    std::ofstream out(path, std::ios::trunc);
    if (!out) throw SweepError(path + ": cannot write");
    for (const CaseRecord& c : cases) out << c.line << "\n";
  }
  std::vector<std::vector<double>> ranks;
  for (std::size_t p = 0; p < first.parameters.size(); ++p) {
    std::vector<double> values;
    for (const CaseRecord& c : cases) values.push_back(c.parameters[p]);
    ranks.push_back(PercentileRanks(values));
  }
  std::vector<ControllerSummary> summaries;
  for (std::size_t k = 0; k < first.controllers.size(); ++k) {
    summaries.push_back(Summarise(cases, k, ranks));
  }
  const bool plotted = options.plots && WritePlots(options.out_dir, first, summaries);
  WriteSummary(options.out_dir + "/summary.md", first, cases, summaries, plotted);
  std::vector<std::string> lines;
  for (const CaseRecord& c : cases) lines.push_back(c.line);
  AppendStabilitySection(options.out_dir + "/summary.md", options.out_dir, first.sweep, lines,
                         options.plots);
  AppendApparentMassSection(options.out_dir + "/summary.md", lines);
}

SweepObjective ParseSweepObjective(const std::string& text) {
  SweepObjective objective;
  const std::size_t colon = text.find(':');
  const std::string stat = text.substr(0, colon);
  const std::string metric = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (stat == "median") {
    objective.stat = SweepObjective::Stat::kMedian;
  } else if (stat == "mean") {
    objective.stat = SweepObjective::Stat::kMean;
  } else if (stat == "p95") {
    objective.stat = SweepObjective::Stat::kP95;
  } else if (stat == "worst") {
    objective.stat = SweepObjective::Stat::kWorst;
  } else {
    throw SweepError("--objective '" + text +
                     "': STAT must be median, mean, p95 or worst (as in p95:ise)");
  }
  if (metric != "ise" && metric != "rms_force" && metric != "peak_force" && metric != "chatter" &&
      metric != "vibration") {
    throw SweepError("--objective '" + text +
                     "': METRIC must be ise, rms_force, peak_force, chatter or vibration");
  }
  objective.metric = metric;
  return objective;
}

double MetricOf(const Metrics& m, const std::string& metric) {
  if (metric == "ise") return m.ise;
  if (metric == "rms_force") return m.rms_force;
  if (metric == "peak_force") return m.peak_force;
  if (metric == "chatter") return m.chatter;
  return m.vibration_nm;
}

double Statistic(std::vector<double> values, SweepObjective::Stat stat) {
  std::sort(values.begin(), values.end());
  switch (stat) {
    case SweepObjective::Stat::kMedian:
      return Quantile(values, 0.5);
    case SweepObjective::Stat::kMean:
      return std::accumulate(values.begin(), values.end(), 0.0) /
             static_cast<double>(values.size());
    case SweepObjective::Stat::kP95:
      return Quantile(values, 0.95);
    case SweepObjective::Stat::kWorst:
      return values.back();
  }
  return values.back();
}

}  // namespace exo::study
