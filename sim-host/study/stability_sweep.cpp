// SPDX-License-Identifier: MIT
// The stability analysis over a sweep's cases: shards, their merge, the summary and its plot, and
// the confusion matrix against a sweep's trips (stability.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stability.hpp"
#include "sweep.hpp"

namespace exo::study {
namespace {

using nlohmann::json;

// An oscillatory mode this far inside the unstable side grows into a trip; nearer the boundary
// the nonlinearities the linearisation leaves out (Coulomb friction, the boundary layer) hold
// most cases to a limit cycle. Chosen on the even cases of the population (afitsmc with
// inertia_factor 1, no passivity layer: the law as linearised) as the margin whose worse class
// is best, and checked on the odd ones (docs/results.md, "Stability of the coupled system").
constexpr double kTripMargin = -0.08;

std::string Format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// A low-pass corner as the summary names it: 0 is off.
std::string CutoffText(double hz) {
  return hz > 0 ? Format(hz) + " Hz" : std::string("off");
}

// A share in percent to 0.1 (so that 99.96 % does not read as 100 %); "-" of nothing.
std::string Percent(std::size_t part, std::size_t whole) {
  if (whole == 0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%",
                100.0 * static_cast<double>(part) / static_cast<double>(whole));
  return text;
}

json ReadLine(const std::string& where, const std::string& text) {
  try {
    json v = json::parse(text);
    if (v.is_object()) return v;
  } catch (const json::parse_error&) {
  }
  throw SweepError(where + ": not a JSON object");
}

// Two cases' parameter objects, the sweep's (printed to 9 digits) and the analysis's (to 17).
bool SameParameters(const json& a, const json& b) {
  if (!a.is_object() || !b.is_object() || a.size() != b.size()) return false;
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (!b.contains(it.key()) || !it.value().is_number() || !b[it.key()].is_number()) return false;
    const double x = it.value().get<double>(), y = b[it.key()].get<double>();
    if (std::abs(x - y) > 1e-7 * std::max(1.0, std::abs(x))) return false;
  }
  return true;
}

}  // namespace

ClassShares SharesAt(const std::vector<MarginSample>& samples, double margin, int parity) {
  ClassShares shares;
  for (const MarginSample& sample : samples) {
    if (static_cast<int>(sample.index % 2) != parity) continue;
    const bool predicted = sample.damping_ratio < margin;
    if (sample.tripped) {
      ++shares.trips;
      shares.trips_predicted += predicted ? 1 : 0;
    } else {
      ++shares.quiet;
      shares.quiet_predicted += predicted ? 0 : 1;
    }
  }
  return shares;
}

MarginChoice ChooseTripMargin(const std::vector<MarginSample>& samples, int parity) {
  // A class the half lacks counts as fully predicted: with no trips the rule picks the margin
  // nearest zero that keeps the most runs without, with no quiet runs the one that catches the
  // most trips.
  const auto worse = [](const ClassShares& s) {
    const double trips = s.trips > 0 ? static_cast<double>(s.trips_predicted) / s.trips : 1.0;
    const double quiet = s.quiet > 0 ? static_cast<double>(s.quiet_predicted) / s.quiet : 1.0;
    return std::min(trips, quiet);
  };
  MarginChoice best;
  double best_worse = -1;
  for (int step = 0; step <= 30; ++step) {  // from 0 down: the nearest zero wins a tie
    // The decimal as a literal reads it; 0 itself positive, so that it prints as "0".
    const double margin = step == 0 ? 0.0 : -static_cast<double>(step) / 100;
    const ClassShares shares = SharesAt(samples, margin, parity);
    if (worse(shares) > best_worse) {
      best_worse = worse(shares);
      best.margin = margin;
      best.chosen = shares;
    }
  }
  best.held_out = SharesAt(samples, best.margin, 1 - parity);
  return best;
}

std::pair<double, double> WilsonInterval(std::size_t k, std::size_t n) {
  if (n == 0) return {0.0, 1.0};
  constexpr double kZ = 1.96;
  const double count = static_cast<double>(n);
  const double p = static_cast<double>(k) / count;
  const double scale = 1 + kZ * kZ / count;
  const double centre = (p + kZ * kZ / (2 * count)) / scale;
  const double half = kZ * std::sqrt(p * (1 - p) / count + kZ * kZ / (4 * count * count)) / scale;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};  // rounding stays inside
}

std::string RunStabilityShard(const StabilityShardOptions& options) {
  if (options.shards < 1 || options.shard >= options.shards) {
    throw SweepError("--shard: K/N needs 0 <= K < N");
  }
  const Sweep sweep = LoadSweep(options.sweep_path);
  const std::vector<control::ControllerKind> controllers =
      options.controllers.empty() ? sweep.controllers : options.controllers;
  std::filesystem::create_directories(options.out_dir);
  const std::string path = options.out_dir + "/stability-shard-" + std::to_string(options.shard) +
                           "-of-" + std::to_string(options.shards) + ".jsonl";
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    if (!out) throw SweepError(partial + ": cannot write");
    json header = {{"analysis", "stability"},
                   {"sweep", sweep.name},
                   {"fingerprint", sweep.fingerprint},
                   {"count", sweep.count},
                   {"shard", options.shard},
                   {"shards", options.shards},
                   {"inertia_factor", options.params.feedforward.inertia_factor},
                   {"wearable_inertia_factor", options.params.sliding.wearable_inertia_factor},
                   {"force_cutoff_hz", options.params.feedforward.force_cutoff_hz},
                   {"wearable_force_cutoff_hz", options.params.sliding.wearable_force_cutoff_hz}};
    header["controllers"] = json::array();
    for (const auto kind : controllers)
      header["controllers"].push_back(control::ControllerName(kind));
    header["parameters"] = json::array();
    for (const SweepParameter& p : sweep.parameters) {
      header["parameters"].push_back(SweepParameterNames()[static_cast<std::size_t>(p.id)]);
    }
    out << header.dump() << "\n";
    for (std::size_t i = options.shard; i < sweep.count; i += options.shards) {
      const SweepCase c = MakeCase(sweep, i);
      std::string line = "{\"case\": " + std::to_string(i) + ", \"scenario\": " +
                         json(sweep.scenarios[static_cast<std::size_t>(c.base)].name).dump() +
                         ", \"parameters\": {";
      for (std::size_t k = 0; k < sweep.parameters.size(); ++k) {
        line +=
            (k > 0 ? ", " : "") +
            json(SweepParameterNames()[static_cast<std::size_t>(sweep.parameters[k].id)]).dump() +
            ": " + json(c.values[k]).dump();
      }
      line += "}, \"runs\": [";
      for (std::size_t k = 0; k < controllers.size(); ++k) {
        const StabilityResult r = AnalyseStability(c.scenario, controllers[k], options.params);
        line += std::string(k > 0 ? ", " : "") + "{\"controller\": \"" + r.controller +
                "\", \"stability\": " + StabilityJson(r, false) + "}";
      }
      out << line << "]}\n";
    }
    out.flush();
    if (!out) throw SweepError(partial + ": write failed");
  }
  std::filesystem::rename(partial, path);
  return path;
}

void MergeStability(const StabilityMergeOptions& options) {
  if (options.shard_paths.empty()) throw SweepError("stability --merge: no shard files given");
  json first;
  std::vector<json> cases;
  std::vector<bool> present;
  for (const std::string& file : options.shard_paths) {
    std::ifstream in(file);
    if (!in) throw SweepError(file + ": cannot open shard file");
    std::string text;
    if (!std::getline(in, text)) throw SweepError(file + ":1: empty shard file");
    const json header = ReadLine(file + ":1", text);
    if (!header.contains("analysis") || header["analysis"] != "stability") {
      throw SweepError(file + ":1: not a stability shard");
    }
    if (first.is_null()) {
      first = header;
      cases.resize(header["count"].get<std::size_t>());
      present.assign(cases.size(), false);
    } else {
      // The law's every linearised option: shards of another factor or cutoff are another
      // analysis (a key missing from both, an older shard's, is the same).
      for (const char* key : {"sweep", "fingerprint", "count", "shards", "controllers",
                              "parameters", "inertia_factor", "wearable_inertia_factor",
                              "force_cutoff_hz", "wearable_force_cutoff_hz"}) {
        if (header.value(key, json()) != first.value(key, json())) {
          throw SweepError(file + ":1: '" + key + "' differs from " + options.shard_paths[0] +
                           "'s: the shards are not of one analysis");
        }
      }
    }
    for (std::size_t number = 2; std::getline(in, text); ++number) {
      const json c = ReadLine(file + ":" + std::to_string(number), text);
      if (!c.contains("case") || !c["case"].is_number_unsigned() || !c.contains("runs") ||
          !c["runs"].is_array()) {
        throw SweepError(file + ":" + std::to_string(number) + ": a case line needs case and runs");
      }
      const auto index = c["case"].get<std::size_t>();
      if (index >= cases.size() || present[index]) {
        throw SweepError(file + ":" + std::to_string(number) + ": case " + std::to_string(index) +
                         " out of range or given twice");
      }
      cases[index] = c;
      present[index] = true;
    }
  }
  const auto missing = std::count(present.begin(), present.end(), false);
  if (missing > 0) {
    throw SweepError("missing " + std::to_string(missing) + " of " + std::to_string(cases.size()) +
                     " cases: rerun their shards");
  }
  // The sweep's trips, by case and controller, into the cases' runs.
  if (!options.trips_path.empty()) {
    // Per case and controller: the trip, and the sweep's own analysis of the run, by which a
    // join of another law's trips (another inertia_factor, another sweep) is refused. The
    // passivity layer has no linear part: that it matches is the user's to say.
    struct SweptRun {
      json trip, stability;
      std::string where;
    };
    std::map<std::pair<std::size_t, std::string>, SweptRun> trips;
    std::map<std::size_t, json> swept_parameters;
    std::ifstream in(options.trips_path);
    if (!in) throw SweepError(options.trips_path + ": cannot open");
    std::string text;
    for (std::size_t number = 1; std::getline(in, text); ++number) {
      const std::string where = options.trips_path + ":" + std::to_string(number);
      const json c = ReadLine(where, text);
      if (!c.contains("case")) continue;  // the header
      // A case line without its parameters or a run without its analysis could be of any
      // sweep or law: refused, not joined unchecked.
      if (!c["case"].is_number_unsigned() || !c.contains("parameters") || !c.contains("scenario") ||
          !c.contains("runs") || !c["runs"].is_array()) {
        throw SweepError(where + ": a case line needs case, scenario, parameters and runs");
      }
      const auto index = c["case"].get<std::size_t>();
      if (swept_parameters.count(index) > 0) {
        throw SweepError(where + ": case " + std::to_string(index) + " given twice");
      }
      swept_parameters[index] = {{"scenario", c["scenario"]}, {"parameters", c["parameters"]}};
      for (const json& run : c["runs"]) {
        // The types the join and the table read: a controller's name, its analysis, and a trip
        // that is null or names its cause.
        const bool trip_ok =
            run.contains("trip") &&
            (run["trip"].is_null() || (run["trip"].is_object() && run["trip"].contains("cause") &&
                                       run["trip"]["cause"].is_string()));
        if (!run.is_object() || !run.contains("controller") || !run["controller"].is_string() ||
            !trip_ok || !run.contains("stability") || !run["stability"].is_object()) {
          throw SweepError(where +
                           ": a run needs a controller's name, a trip (null or with its cause) and "
                           "a stability object (a sweep's cases.jsonl)");
        }
        trips[{index, run["controller"].get<std::string>()}] = {run["trip"], run["stability"],
                                                                where};
      }
    }
    std::size_t unjoined = 0;
    for (json& c : cases) {
      const auto index = c["case"].get<std::size_t>();
      const auto swept_case = swept_parameters.find(index);
      if (swept_case != swept_parameters.end() &&
          (swept_case->second["scenario"] != c["scenario"] ||
           !SameParameters(swept_case->second["parameters"], c["parameters"]))) {
        throw SweepError(options.trips_path + ": case " + std::to_string(index) +
                         "'s scenario or parameters differ from the analysis's: the trips are of "
                         "another sweep");
      }
      for (json& run : c["runs"]) {
        const auto it = trips.find({index, run["controller"].get<std::string>()});
        if (it == trips.end()) {
          ++unjoined;
          continue;
        }
        const json& swept = it->second.stability;
        const char* key = "oscillation_damping_ratio";
        if (swept.value(key, json()).is_number() !=
            run["stability"].value(key, json()).is_number()) {
          throw SweepError(it->second.where + ": " + run["controller"].get<std::string>() +
                           "'s oscillation damping ratio is given by only one of the sweep and "
                           "the analysis: the trips are of another law");
        }
        if (swept.value(key, json()).is_number() &&
            std::abs(swept[key].get<double>() - run["stability"][key].get<double>()) > 1e-6) {
          throw SweepError(it->second.where + ": " + run["controller"].get<std::string>() +
                           "'s oscillation damping ratio in the sweep, " +
                           Format(swept[key].get<double>()) + ", is not the analysis's " +
                           Format(run["stability"][key].get<double>()) +
                           ": the trips are of another law (its inertia factor or force cutoff?)");
        }
        run["trip"] = it->second.trip;
      }
    }
    // Every run analysed is joined: a table over fewer cases than it says would mislead.
    if (unjoined > 0) {
      throw SweepError(options.trips_path + ": " + std::to_string(unjoined) +
                       " analysed runs have no trip record (a sweep of other cases or "
                       "controllers?)");
    }
  }
  std::filesystem::create_directories(options.out_dir);
  std::vector<std::string> lines;
  {
    std::ofstream out(options.out_dir + "/stability.jsonl", std::ios::trunc);
    for (const json& c : cases) {
      lines.push_back(c.dump());
      out << lines.back() << "\n";
    }
  }
  std::ofstream md(options.out_dir + "/summary.md", std::ios::trunc);
  md << "# Stability of the coupled system: " << first["sweep"].get<std::string>() << ", "
     << cases.size() << " cases\n\n"
     << "Generated by `exo-study stability --merge` (sweep fingerprint "
     << first["fingerprint"].get<std::string>() << ", inertia_factor "
     << Format(first["inertia_factor"].get<double>()) << ", the wearable afitsmc's "
     << Format(first.value("wearable_inertia_factor", first["inertia_factor"].get<double>()))
     << "; force low-pass " << CutoffText(first.value("force_cutoff_hz", 0.0))
     << ", the wearable afitsmc's " << CutoffText(first.value("wearable_force_cutoff_hz", 0.0))
     << ").\n\n";
  md.close();
  AppendStabilitySection(options.out_dir + "/summary.md", options.out_dir,
                         first["sweep"].get<std::string>(), lines, options.plots);
}

void AppendStabilitySection(const std::string& summary_path, const std::string& out_dir,
                            const std::string& sweep, const std::vector<std::string>& case_lines,
                            bool plots) {
  std::vector<json> cases;
  for (const std::string& line : case_lines) cases.push_back(ReadLine(summary_path, line));
  if (cases.empty() || !cases[0]["runs"].is_array() || cases[0]["runs"].empty() ||
      !cases[0]["runs"][0].contains("stability")) {
    return;  // no analysis in these lines
  }
  std::vector<std::string> controllers;
  for (const json& run : cases[0]["runs"]) controllers.push_back(run["controller"]);
  const json& first_parameters = cases[0]["parameters"];
  const bool has_cuff = first_parameters.contains("cuff_damping_nsm");
  bool any_trips = false;
  std::ofstream md(summary_path, std::ios::app);
  md << "\n## Stability of the linearised closed loop\n\n"
     << "Each case's closed loop linearised at its start pose (docs/results.md, \"Stability of "
        "the coupled system\"). Unstable: some |z| >= 1; a drift is a real z > 1 (a divergence "
        "without oscillation), an oscillation a complex pair (or a real z <= -1) outside the unit "
        "circle. Least "
        "damping ratio: median / 5th percentile / least.\n\n"
     << "| controller | linearised | unstable | of them oscillating | least damping ratio | "
        "its frequency, median [Hz] |\n|---|---|---|---|---|---|\n";
  std::string data;  // plot data: per controller, two blocks (no trip, tripped)
  std::string agreement, notes;
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    std::vector<double> zeta, frequency;
    std::size_t unstable = 0, oscillating = 0, analysed = 0;
    std::string how = "none";
    // [analysis says unstable][tripped], for "unstable" and for "oscillating".
    std::size_t any[2][2] = {{0, 0}, {0, 0}}, osc[2][2] = {{0, 0}, {0, 0}};
    std::size_t margin[2][2] = {{0, 0}, {0, 0}};
    std::size_t joined = 0;
    std::map<std::string, std::size_t> causes[2];  // by the oscillation verdict
    std::vector<MarginSample> samples;
    std::string blocks[2];
    for (const json& c : cases) {
      const json& run = c["runs"][k];
      const json& s = run["stability"];
      how = s["linearised"].get<std::string>();
      if (how == "none") continue;
      ++analysed;
      const bool is_unstable = !s["stable"].get<bool>();
      const bool is_oscillating = s.value("oscillation", false);
      unstable += is_unstable ? 1 : 0;
      oscillating += is_oscillating ? 1 : 0;
      zeta.push_back(s["min_damping_ratio"].is_number() ? s["min_damping_ratio"].get<double>()
                                                        : -1.0);
      frequency.push_back(s["frequency_hz"].is_number() ? s["frequency_hz"].get<double>() : 0.0);
      bool tripped = false;
      if (run.contains("trip")) {
        tripped = !run["trip"].is_null();
        ++joined;
        ++any[is_unstable ? 1 : 0][tripped ? 1 : 0];
        ++osc[is_oscillating ? 1 : 0][tripped ? 1 : 0];
        ++margin[s.value("oscillation_damping_ratio", 1.0) < kTripMargin ? 1 : 0][tripped ? 1 : 0];
        if (tripped) ++causes[is_oscillating ? 1 : 0][run["trip"]["cause"].get<std::string>()];
        samples.push_back(
            {c["case"].get<std::size_t>(), s.value("oscillation_damping_ratio", 1.0), tripped});
      }
      if (has_cuff) {
        blocks[tripped ? 1 : 0] += Format(c["parameters"]["cuff_damping_nsm"].get<double>()) + " " +
                                   Format(s.value("oscillation_damping_ratio", 1.0)) + " " +
                                   Format(zeta.back()) + "\n";
      }
    }
    md << "| " << controllers[k] << " | " << how << " | ";
    data += blocks[0] + "\n\n" + blocks[1] + "\n\n";
    if (analysed == 0) {
      md << "not linearised | | | |\n";
      continue;
    }
    std::sort(zeta.begin(), zeta.end());
    std::sort(frequency.begin(), frequency.end());
    const auto share = [&](std::size_t n) {
      return std::to_string(n) + " (" + Format(100.0 * static_cast<double>(n) / analysed) + " %)";
    };
    md << share(unstable) << " | " << share(oscillating) << " | " << Format(Quantile(zeta, 0.5))
       << " / " << Format(Quantile(zeta, 0.05)) << " / " << Format(zeta.front()) << " | "
       << Format(Quantile(frequency, 0.5)) << " |\n";
    if (joined == 0) continue;
    any_trips = true;
    // Agreement over all cases, and per class: the trips predicted, the runs without one.
    const auto line = [&](const std::string& what, const std::size_t(&m)[2][2]) {
      return "| " + controllers[k] + " | " + what + " | " + std::to_string(m[1][1]) + " | " +
             std::to_string(m[1][0]) + " | " + std::to_string(m[0][1]) + " | " +
             std::to_string(m[0][0]) + " | " + Percent(m[1][1] + m[0][0], joined) + " | " +
             Percent(m[1][1], m[1][1] + m[0][1]) + " | " + Percent(m[0][0], m[0][0] + m[1][0]) +
             " |\n";
    };
    agreement += line("unstable", any) + line("oscillating", osc) +
                 line("oscillating, damping ratio < " + Format(kTripMargin), margin);
    // The margin out of sample: chosen on each half, judged on the other.
    for (int parity = 0; parity < 2; ++parity) {
      const MarginChoice choice = ChooseTripMargin(samples, parity);
      const ClassShares& held = choice.held_out;
      const auto interval = [](std::size_t part, std::size_t whole) {
        if (whole == 0) return std::string();  // Percent's "-": no interval of nothing
        const auto [low, high] = WilsonInterval(part, whole);
        char text[48];
        std::snprintf(text, sizeof text, " (95 %% interval %.1f-%.1f %%)", 100 * low, 100 * high);
        return std::string(text);
      };
      notes +=
          std::string("- Margin chosen on the ") + (parity == 0 ? "even" : "odd") + " cases (" +
          controllers[k] + "; the worse class best, -0.30 to 0 in 0.01): " + Format(choice.margin) +
          ", there " + Percent(choice.chosen.trips_predicted, choice.chosen.trips) +
          " of the trips and " + Percent(choice.chosen.quiet_predicted, choice.chosen.quiet) +
          " of the runs without; on the " + (parity == 0 ? "odd" : "even") + " cases " +
          Percent(held.trips_predicted, held.trips) + interval(held.trips_predicted, held.trips) +
          " and " + Percent(held.quiet_predicted, held.quiet) +
          interval(held.quiet_predicted, held.quiet) + "\n";
    }
    for (int v = 1; v >= 0; --v) {
      notes +=
          std::string(v == 1 ? "- Trips of oscillating cases (" : "- Trips of the other cases (") +
          controllers[k] + "):";
      if (causes[v].empty()) notes += " none";
      for (const auto& [cause, n] : causes[v]) notes += " " + cause + " " + std::to_string(n);
      notes += "\n";
    }
  }
  if (any_trips) {
    md << "\nAgainst the trips with the device's limits:\n\n"
       << "| controller | verdict | unstable & trip | unstable & no trip | stable & trip | stable "
          "& no trip | agreement | of the trips | of the runs without |\n"
          "|---|---|---|---|---|---|---|---|---|\n"
       << agreement << "\n"
       << notes;
  }
  if (!has_cuff || !plots || std::system("command -v gnuplot > /dev/null 2>&1") != 0) return;
  const std::string dir = out_dir + "/plot-data";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/stability.dat") << data;
  std::string series;
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    for (int t = 0; t < (any_trips ? 2 : 1); ++t) {
      series += std::string(series.empty() ? "" : ", ") + "'" + dir + "/stability.dat' index " +
                std::to_string(2 * k + static_cast<std::size_t>(t)) + " using 1:2 with points " +
                (t == 0 ? "pt 7 ps 0.5" : "pt 2 ps 0.8") + " title '" + controllers[k] +
                (!any_trips ? "'"
                 : t == 0   ? " (no trip)'"
                            : " (tripped)'");
    }
  }
  {
    std::ofstream gp(dir + "/stability.gp");
    gp << "set terminal pngcairo size 1000,600 noenhanced\nset grid\nset key bottom right\n"
       << "set output '" << out_dir << "/stability_damping.png'\n"
       << "set title '" << sweep
       << ": least damping ratio of the linearised closed loop, oscillatory modes'\n"
       << "set xlabel 'cuff damping [N s/m]'\nset ylabel 'least damping ratio'\n"
       << "set key top left\nset yrange [-0.5:0.5]\nplot " << series
       << ", 0 with lines lt 0 notitle\n";
  }
  if (std::system(("gnuplot '" + dir + "/stability.gp' 2>/dev/null").c_str()) == 0) {
    md << "\n![least damping ratio of the oscillatory modes against the cuff's damping (a drift, "
          "real z > 1, has -1 and is counted in the table, not drawn)](stability_damping.png)\n";
  }
}

}  // namespace exo::study
