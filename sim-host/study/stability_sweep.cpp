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

std::string Format(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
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

}  // namespace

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
    json header = {{"analysis", "stability"},  {"sweep", sweep.name},
                   {"fingerprint", sweep.fingerprint}, {"count", sweep.count},
                   {"shard", options.shard},   {"shards", options.shards},
                   {"inertia_factor", options.params.feedforward.inertia_factor}};
    header["controllers"] = json::array();
    for (const auto kind : controllers) header["controllers"].push_back(control::ControllerName(kind));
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
        line += (k > 0 ? ", " : "") +
                json(SweepParameterNames()[static_cast<std::size_t>(sweep.parameters[k].id)])
                    .dump() +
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
      for (const char* key : {"sweep", "fingerprint", "count", "shards", "controllers",
                              "parameters", "inertia_factor"}) {
        if (header[key] != first[key]) {
          throw SweepError(file + ":1: '" + key + "' differs from " + options.shard_paths[0] +
                           "'s: the shards are not of one analysis");
        }
      }
    }
    for (std::size_t number = 2; std::getline(in, text); ++number) {
      const json c = ReadLine(file + ":" + std::to_string(number), text);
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
  // The sweep's trips, by case and controller.
  std::map<std::pair<std::size_t, std::string>, std::string> trips;  // "" : no trip
  if (!options.trips_path.empty()) {
    std::ifstream in(options.trips_path);
    if (!in) throw SweepError(options.trips_path + ": cannot open");
    std::string text;
    for (std::size_t number = 1; std::getline(in, text); ++number) {
      const json c = ReadLine(options.trips_path + ":" + std::to_string(number), text);
      if (!c.contains("case")) continue;
      for (const json& run : c["runs"]) {
        const json& trip = run["trip"];
        trips[{c["case"].get<std::size_t>(), run["controller"].get<std::string>()}] =
            trip.is_null() ? "" : trip["cause"].get<std::string>();
      }
    }
  }
  std::filesystem::create_directories(options.out_dir);
  {
    std::ofstream out(options.out_dir + "/stability.jsonl", std::ios::trunc);
    for (const json& c : cases) out << c.dump() << "\n";
  }
  const std::vector<std::string> controllers = first["controllers"];
  const std::vector<std::string> parameters = first["parameters"];
  const auto cuff = std::find(parameters.begin(), parameters.end(), "cuff_damping_nsm");
  std::ofstream md(options.out_dir + "/summary.md", std::ios::trunc);
  md << "# Stability of the coupled system: " << first["sweep"].get<std::string>() << ", "
     << cases.size() << " cases\n\n"
     << "Generated by `exo-study stability --merge` (sweep fingerprint "
     << first["fingerprint"].get<std::string>() << ", inertia_factor "
     << Format(first["inertia_factor"].get<double>())
     << "). Each case's closed loop linearised at its start pose (docs/results.md, \"Stability of "
        "the coupled system\"); least damping ratio: median / 5th percentile / least.\n\n"
     << "| controller | linearised | unstable | least damping ratio | its frequency (median) "
        "[Hz] |\n|---|---|---|---|---|\n";
  std::string data;  // plot data: one block per controller and trip state
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    std::vector<double> zeta, frequency;
    std::size_t unstable = 0, analysed = 0;
    std::string how = "none";
    // Confusion against the trips: [unstable][tripped].
    std::size_t confusion[2][2] = {{0, 0}, {0, 0}};
    std::map<std::string, std::size_t> stable_trip_causes, unstable_trip_causes;
    std::string blocks[2];
    for (const json& c : cases) {
      const json& s = c["runs"][k]["stability"];
      how = s["linearised"].get<std::string>();
      if (how == "none") continue;
      ++analysed;
      const bool is_unstable = !s["stable"].get<bool>();
      unstable += is_unstable ? 1 : 0;
      zeta.push_back(s["min_damping_ratio"].is_number() ? s["min_damping_ratio"].get<double>()
                                                        : -1.0);
      frequency.push_back(s["frequency_hz"].is_number() ? s["frequency_hz"].get<double>() : 0.0);
      bool tripped = false;
      const auto it = trips.find({c["case"].get<std::size_t>(), controllers[k]});
      if (it != trips.end()) {
        tripped = !it->second.empty();
        ++confusion[is_unstable ? 1 : 0][tripped ? 1 : 0];
        if (tripped) ++(is_unstable ? unstable_trip_causes : stable_trip_causes)[it->second];
      }
      if (cuff != parameters.end()) {
        blocks[tripped ? 1 : 0] += Format(c["parameters"][*cuff].get<double>()) + " " +
                                   Format(zeta.back()) + "\n";
      }
    }
    md << "| " << controllers[k] << " | " << how << " | ";
    if (analysed == 0) {
      md << "not linearised | | |\n";
      data += "\n\n\n\n";
      continue;
    }
    std::vector<double> sorted = zeta, sorted_f = frequency;
    std::sort(sorted.begin(), sorted.end());
    std::sort(sorted_f.begin(), sorted_f.end());
    md << unstable << " of " << analysed << " (" << Format(100.0 * unstable / analysed) << " %) | "
       << Format(Quantile(sorted, 0.5)) << " / " << Format(Quantile(sorted, 0.05)) << " / "
       << Format(sorted.front()) << " | " << Format(Quantile(sorted_f, 0.5)) << " |\n";
    data += blocks[0] + "\n\n" + blocks[1] + "\n\n";
    const std::size_t joined = confusion[0][0] + confusion[0][1] + confusion[1][0] + confusion[1][1];
    if (joined > 0) {
      const double agree = 100.0 * static_cast<double>(confusion[1][1] + confusion[0][0]) /
                           static_cast<double>(joined);
      md << "\n**" << controllers[k] << " against the sweep's trips** (" << joined
         << " cases): unstable & trip " << confusion[1][1] << ", unstable & no trip "
         << confusion[1][0] << ", stable & trip " << confusion[0][1] << ", stable & no trip "
         << confusion[0][0] << "; agreement " << Format(agree) << " %.";
      for (const auto* causes : {&unstable_trip_causes, &stable_trip_causes}) {
        md << (causes == &unstable_trip_causes ? " Trips of unstable cases:" : " Trips of stable cases:");
        if (causes->empty()) md << " none";
        for (const auto& [cause, n] : *causes) md << " " << cause << " " << n;
        md << ".";
      }
      md << "\n\n";
    }
  }
  if (cuff == parameters.end() || !options.plots ||
      std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return;
  }
  const std::string dir = options.out_dir + "/plot-data";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/stability.dat") << data;
  std::string plots;
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    const std::string at = "'" + dir + "/stability.dat' index " + std::to_string(2 * k);
    const std::string tripped = "'" + dir + "/stability.dat' index " + std::to_string(2 * k + 1);
    plots += std::string(k > 0 ? ", " : "") + at + " using 1:2 with points pt 7 ps 0.5 title '" +
             controllers[k] + (trips.empty() ? "'" : " (no trip)'");
    if (!trips.empty()) {
      plots += ", " + tripped + " using 1:2 with points pt 2 ps 0.8 title '" + controllers[k] +
               " (tripped)'";
    }
  }
  {
    std::ofstream gp(dir + "/stability.gp");
    gp << "set terminal pngcairo size 1000,600 noenhanced\nset grid\nset key bottom right\n"
       << "set output '" << options.out_dir << "/stability_damping.png'\n"
       << "set title '" << first["sweep"].get<std::string>()
       << ": least damping ratio of the linearised closed loop'\n"
       << "set xlabel 'cuff damping [N s/m]'\nset ylabel 'least damping ratio'\n"
       << "set yrange [-0.3:1.05]\nplot " << plots << ", 0 with lines lt 0 notitle\n";
  }
  if (std::system(("gnuplot '" + dir + "/stability.gp' 2>/dev/null").c_str()) == 0) {
    md << "![least damping ratio against the cuff's damping](stability_damping.png)\n";
  }
}

}  // namespace exo::study
