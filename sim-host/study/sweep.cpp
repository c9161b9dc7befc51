// SPDX-License-Identifier: MIT
// Sweep files, their cases and the shards that run them (sweep.hpp).
#include "sweep.hpp"

#include <toml++/toml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>

#include "exo/boards/toml_reader.hpp"
#include "feel.hpp"
#include "parallel.hpp"
#include "stability.hpp"

namespace exo::study {
namespace {

using control::ControllerKind;

// One sweepable parameter: its closed range and how a value goes into a scenario.
struct ParameterInfo {
  const char* name;
  double low, high;
  std::function<void(Scenario&, double)> apply;
};

const std::vector<ParameterInfo>& Parameters() {
  static const std::vector<ParameterInfo> kParameters = {
      {"length_scale", 0.5, 1.5, [](Scenario& s, double v) { s.length_scale *= v; }},
      {"mass_scale", 0.2, 5, [](Scenario& s, double v) { s.mass_scale *= v; }},
      {"coulomb_scale", 0, 10, [](Scenario& s, double v) { s.coulomb_nm *= v; }},
      {"viscous_scale", 0, 10, [](Scenario& s, double v) { s.viscous_nms *= v; }},
      {"armature_scale", 0.1, 10, [](Scenario& s, double v) { s.armature_kgm2 *= v; }},
      {"hand_mass_kg", 0.1, 20, [](Scenario& s, double v) { s.hand_mass_kg = v; }},
      {"hand_damping_nsm", 0, 1000, [](Scenario& s, double v) { s.hand_damping_nsm = v; }},
      {"hand_stiffness_nm", 0, 1e5, [](Scenario& s, double v) { s.hand_stiffness_nm = v; }},
      {"cuff_stiffness_nm", 10, 1e6, [](Scenario& s, double v) { s.cuff_stiffness_nm = v; }},
      {"cuff_damping_nsm", 0, 1e4, [](Scenario& s, double v) { s.cuff_damping_nsm = v; }},
      {"sensor_noise_n", 0, 10, [](Scenario& s, double v) { s.sensor_noise_n = v; }},
      {"sensor_bias_x_n", -50, 50, [](Scenario& s, double v) { s.sensor_bias_n.x() = v; }},
      {"sensor_bias_y_n", -50, 50, [](Scenario& s, double v) { s.sensor_bias_n.y() = v; }},
      {"sensor_bias_z_n", -50, 50, [](Scenario& s, double v) { s.sensor_bias_n.z() = v; }},
      {"force_amplitude_scale", 0, 10,
       [](Scenario& s, double v) {
         for (ForceTerm& f : s.force) f.amplitude_n *= v;
       }},
      {"force_frequency_scale", 0.05, 20,
       [](Scenario& s, double v) {
         for (ForceTerm& f : s.force) f.frequency_rad_s *= v;
       }},
  };
  return kParameters;
}

class Reader : public boards::TomlReader<SweepError> {
 public:
  using TomlReader::TomlReader;
};

std::uint64_t Fnv1a(const std::string& text, std::uint64_t hash = 1469598103934665603ULL) {
  for (const unsigned char c : text) {
    hash = (hash ^ c) * 1099511628211ULL;
  }
  return hash;
}

// SplitMix64's finaliser: a bijection of 64-bit words that spreads every input bit.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A random stream per (seed, case, parameter): a parameter's value does not change when another
// parameter is added to or removed from the file. Uniform doubles from the top 53 bits, so the
// values are the same with every standard library.
class CaseRandom {
 public:
  CaseRandom(std::uint64_t seed, std::uint64_t index, std::uint64_t stream)
      : state_(Mix(seed ^ Mix(index ^ Mix(stream)))) {}
  double Uniform() {  // [0, 1)
    state_ += 0x9e3779b97f4a7c15ULL;
    return static_cast<double>(Mix(state_) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

const std::uint64_t kNoiseSeedStream = 0xffffULL;

Distribution ParseDistribution(const Reader& r, const toml::node& node, const ParameterInfo& info) {
  const std::string key = std::string("parameters.") + info.name;
  const toml::table& t = r.Table(node, key);
  r.OnlyKeys(t, {"value", "uniform", "log_uniform", "normal", "grid", "min", "max"}, key + ".");
  const char* kinds[] = {"value", "uniform", "log_uniform", "normal", "grid"};
  int given = 0;
  Distribution d;
  for (int k = 0; k < 5; ++k) {
    if (t.get(kinds[k]) != nullptr) {
      ++given;
      d.kind = static_cast<Distribution::Kind>(k);
    }
  }
  if (given != 1) {
    r.Fail(t.source(),
           "'" + key + "' must have exactly one of value, uniform, log_uniform, normal, grid");
  }
  const auto in_range = [&](const toml::node& n, double v, const std::string& what) {
    if (v < info.low || v > info.high) {
      char range[96];
      std::snprintf(range, sizeof range, " must lie in [%g, %g]", info.low, info.high);
      r.Fail(n.source(), "'" + what + "'" + range);
    }
  };
  const auto pair = [&](const char* kind) {
    const toml::node& n = *t.get(kind);
    const toml::array& array = r.Array(n, key + "." + kind);
    if (array.size() != 2) {
      r.Fail(n.source(), "'" + key + "." + kind + "' must be an array of 2 numbers");
    }
    d.a = r.Number(*array.get(0), key + "." + kind + "[0]");
    d.b = r.Number(*array.get(1), key + "." + kind + "[1]");
    return &n;
  };
  if ((t.get("min") != nullptr || t.get("max") != nullptr) &&
      d.kind != Distribution::Kind::kNormal) {
    r.Fail(t.source(), "'" + key + "': min and max belong to a normal distribution");
  }
  switch (d.kind) {
    case Distribution::Kind::kValue: {
      const toml::node& n = *t.get("value");
      d.a = r.Number(n, key + ".value");
      in_range(n, d.a, key + ".value");
      break;
    }
    case Distribution::Kind::kUniform:
    case Distribution::Kind::kLogUniform: {
      const char* kind = d.kind == Distribution::Kind::kUniform ? "uniform" : "log_uniform";
      const toml::node* n = pair(kind);
      in_range(*n, d.a, key + "." + kind + "[0]");
      in_range(*n, d.b, key + "." + kind + "[1]");
      if (d.a > d.b) r.Fail(n->source(), "'" + key + "." + kind + "' must be [low, high]");
      if (d.kind == Distribution::Kind::kLogUniform && !(d.a > 0)) {
        r.Fail(n->source(), "'" + key + ".log_uniform' must be positive");
      }
      break;
    }
    case Distribution::Kind::kNormal: {
      const toml::node* n = pair("normal");
      in_range(*n, d.a, key + ".normal[0]");
      if (!(d.b >= 0))
        r.Fail(n->source(), "'" + key + ".normal[1]' (deviation) must not be negative");
      d.low = info.low;
      d.high = info.high;
      if (const toml::node* m = t.get("min")) {
        d.low = r.Number(*m, key + ".min");
        in_range(*m, d.low, key + ".min");
      }
      if (const toml::node* m = t.get("max")) {
        d.high = r.Number(*m, key + ".max");
        in_range(*m, d.high, key + ".max");
      }
      if (d.low > d.high) r.Fail(t.source(), "'" + key + "': min must not exceed max");
      break;
    }
    case Distribution::Kind::kGrid: {
      const toml::node& n = *t.get("grid");
      const toml::array& array = r.Array(n, key + ".grid");
      if (array.empty() || array.size() > 1000) {
        r.Fail(n.source(), "'" + key + ".grid' must hold 1 to 1000 numbers");
      }
      for (std::size_t i = 0; i < array.size(); ++i) {
        const std::string at = key + ".grid[" + std::to_string(i) + "]";
        d.grid.push_back(r.Number(*array.get(i), at));
        in_range(*array.get(i), d.grid.back(), at);
      }
      break;
    }
  }
  return d;
}

double Draw(const Distribution& d, CaseRandom& random) {
  switch (d.kind) {
    case Distribution::Kind::kValue:
      return d.a;
    case Distribution::Kind::kUniform:
      return d.a + (d.b - d.a) * random.Uniform();
    case Distribution::Kind::kLogUniform:
      return d.a * std::pow(d.b / d.a, random.Uniform());
    case Distribution::Kind::kNormal: {
      // Box-Muller; 1 - U lies in (0, 1], so the logarithm is finite.
      const double radius = std::sqrt(-2.0 * std::log(1.0 - random.Uniform()));
      const double v = d.a + d.b * radius * std::cos(2.0 * M_PI * random.Uniform());
      return std::min(std::max(v, d.low), d.high);
    }
    case Distribution::Kind::kGrid:
      break;  // grids are indexed by the case, not drawn
  }
  return d.a;
}

// A JSON string literal: names come from files, so quotes, backslashes and control characters
// are escaped.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// A law option in the header: the shortest of 9 and 17 digits that reads back as the same double,
// so that shards of two options that differ only past the ninth digit do not merge, and a resume
// compares what was typed with what was run.
std::string ExactNumber(double v) {
  const std::string short_text = Number(v);
  if (std::strtod(short_text.c_str(), nullptr) == v) return short_text;
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace

const std::vector<std::string>& SweepParameterNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const ParameterInfo& p : Parameters()) names.emplace_back(p.name);
    return names;
  }();
  return kNames;
}

Sweep LoadSweep(const std::string& path) {
  const std::string text = boards::ReadTextFile<SweepError>(path, "sweep file");
  const Reader r(path);
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& error) {
    r.Fail(error.source(), std::string(error.description()));
  }
  r.OnlyKeys(root, {"sweep", "parameters"}, "");
  const toml::table& s = r.Table(r.Required(root, "sweep", ""), "sweep");
  r.OnlyKeys(s,
             {"name", "description", "scenarios", "controllers", "count", "seed", "duration_s",
              "apparent_mass"},
             "sweep.");
  Sweep sweep;
  sweep.file = path;
  sweep.name = r.String(r.Required(s, "name", "sweep."), "sweep.name");
  if (const toml::node* n = s.get("description")) {
    sweep.description = r.String(*n, "sweep.description");
  }
  std::uint64_t hash = Fnv1a(text);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const toml::node& scenarios_node = r.Required(s, "scenarios", "sweep.");
  const toml::array& scenarios = r.Array(scenarios_node, "sweep.scenarios");
  if (scenarios.empty() || scenarios.size() > 100) {
    r.Fail(scenarios_node.source(), "'sweep.scenarios' must name 1 to 100 scenario files");
  }
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const toml::node& n = *scenarios.get(i);
    const std::string name = r.String(n, "sweep.scenarios[" + std::to_string(i) + "]");
    const std::string scenario_path = (dir / name).string();
    try {
      sweep.scenarios.push_back(LoadScenario(scenario_path));
    } catch (const ScenarioError& error) {
      r.Fail(n.source(), std::string("scenario '") + name + "': " + error.what());
    }
    hash = Fnv1a(boards::ReadTextFile<SweepError>(scenario_path, "scenario file"), hash);
  }
  const toml::node& controllers_node = r.Required(s, "controllers", "sweep.");
  const toml::array& controllers = r.Array(controllers_node, "sweep.controllers");
  if (controllers.empty()) r.Fail(controllers_node.source(), "'sweep.controllers' is empty");
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    const toml::node& n = *controllers.get(i);
    const std::string name = r.String(n, "sweep.controllers[" + std::to_string(i) + "]");
    ControllerKind kind{};
    if (!control::ParseControllerName(name.c_str(), &kind)) {
      r.Fail(n.source(), "unknown controller '" + name + "'");
    }
    for (const ControllerKind k : sweep.controllers) {
      if (k == kind) r.Fail(n.source(), "controller '" + name + "' is named twice");
    }
    sweep.controllers.push_back(kind);
  }
  const toml::node& count = r.Required(s, "count", "sweep.");
  const auto count_value = Reader::Integer(count);
  if (!count_value || *count_value < 1 || *count_value > 10000000) {
    r.Fail(count.source(), "'sweep.count' must be an integer from 1 to 10000000");
  }
  sweep.count = static_cast<std::size_t>(*count_value);
  const toml::node& seed = r.Required(s, "seed", "sweep.");
  const auto seed_value = Reader::Integer(seed);
  if (!seed_value || *seed_value < 0) {
    r.Fail(seed.source(), "'sweep.seed' must be a non-negative integer");
  }
  sweep.seed = static_cast<std::uint64_t>(*seed_value);
  if (const toml::node* n = s.get("duration_s")) {
    sweep.duration_s = r.Positive(*n, "sweep.duration_s");
    if (sweep.duration_s > 86400) r.Fail(n->source(), "'sweep.duration_s' must be at most a day");
  }
  if (const toml::node* n = s.get("apparent_mass")) {
    if (!n->is_boolean()) r.Fail(n->source(), "'sweep.apparent_mass' must be true or false");
    sweep.apparent_mass = n->value<bool>().value_or(false);
  }
  if (const toml::node* p = root.get("parameters")) {
    const toml::table& parameters = r.Table(*p, "parameters");
    std::set<std::string> known(SweepParameterNames().begin(), SweepParameterNames().end());
    r.OnlyKeys(parameters, known, "parameters.");
    const std::vector<ParameterInfo>& infos = Parameters();
    for (std::size_t id = 0; id < infos.size(); ++id) {
      if (const toml::node* n = parameters.get(infos[id].name)) {
        sweep.parameters.push_back({static_cast<int>(id), ParseDistribution(r, *n, infos[id])});
      }
    }
  }
  char fingerprint[17];
  std::snprintf(fingerprint, sizeof fingerprint, "%016llx", static_cast<unsigned long long>(hash));
  sweep.fingerprint = fingerprint;
  return sweep;
}

SweepCase MakeCase(const Sweep& sweep, std::size_t index) {
  SweepCase c;
  c.index = index;
  // The grid, scenarios first, is walked in mixed radix by the case index.
  std::size_t rest = index;
  c.base = static_cast<int>(rest % sweep.scenarios.size());
  rest /= sweep.scenarios.size();
  c.scenario = sweep.scenarios[static_cast<std::size_t>(c.base)];
  for (const SweepParameter& p : sweep.parameters) {
    double v = 0;
    if (p.distribution.kind == Distribution::Kind::kGrid) {
      const std::vector<double>& grid = p.distribution.grid;
      v = grid[rest % grid.size()];
      rest /= grid.size();
    } else {
      CaseRandom random(sweep.seed, index, static_cast<std::uint64_t>(p.id));
      v = Draw(p.distribution, random);
    }
    c.values.push_back(v);
    Parameters()[static_cast<std::size_t>(p.id)].apply(c.scenario, v);
  }
  // Every case has its own sensor noise.
  c.scenario.seed = Mix(sweep.seed ^ Mix(index ^ Mix(kNoiseSeedStream))) >> 16;
  if (sweep.duration_s > 0) c.scenario.duration_s = sweep.duration_s;
  c.scenario.name = c.scenario.name + "#" + std::to_string(index);
  return c;
}

CaseRun RunCase(const Scenario& scenario, ControllerKind controller,
                const control::ControllerParams<double, 5>& params) {
  RunOptions options;
  options.controller = controller;
  options.params = params;
  options.keep_samples = false;
  options.end_at_fault = true;
  RunResult result = RunInProcess(scenario, options);
  CaseRun run;
  run.controller = controller;
  if (result.fault_tick >= 0) {
    run.trip_tick = result.fault_tick;
    run.trip_cause = result.fault_cause;
    run.trip_joint = result.fault_joint;
    options.study_limits = true;
    options.end_at_fault = false;
    result = RunInProcess(scenario, options);
    run.study_fault_tick = result.fault_tick;
  }
  run.metrics = result.metrics;
  run.finite = result.finite;
  run.max_command_nm = result.max_command_nm;
  return run;
}

std::string CaseJson(const Sweep& sweep, const SweepCase& c, const std::vector<CaseRun>& runs,
                     const std::string& unpowered_mass_json) {
  std::string line = "{\"case\": " + std::to_string(c.index) + ", \"scenario\": " +
                     Quoted(sweep.scenarios[static_cast<std::size_t>(c.base)].name) +
                     ", \"noise_seed\": " + std::to_string(c.scenario.seed) + ", \"parameters\": {";
  for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
    line += (i > 0 ? ", \"" : "\"") +
            SweepParameterNames()[static_cast<std::size_t>(sweep.parameters[i].id)] +
            "\": " + Number(c.values[i]);
  }
  line += "}, \"runs\": [";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const CaseRun& r = runs[i];
    const Metrics& m = r.metrics;
    const bool ok = r.finite;
    line += std::string(i > 0 ? ", " : "") + "{\"controller\": \"" +
            control::ControllerName(r.controller) + "\", \"finite\": " + (ok ? "true" : "false");
    const std::pair<const char*, double> metrics[] = {{"ise", m.ise},
                                                      {"itse", m.itse},
                                                      {"ce", m.ce},
                                                      {"acm", m.acm},
                                                      {"chatter", m.chatter},
                                                      {"rms_force", m.rms_force},
                                                      {"peak_force", m.peak_force},
                                                      {"vibration_nm", m.vibration_nm},
                                                      {"max_command_nm", r.max_command_nm}};
    for (const auto& [name, value] : metrics) {
      line += std::string(", \"") + name + "\": " + (ok ? Number(value) : "null");
    }
    if (r.trip_tick >= 0) {
      line += std::string(", \"trip\": {\"cause\": \"") + app::FaultCauseName(r.trip_cause) +
              "\", \"joint\": " + (r.trip_joint >= 0 ? std::to_string(r.trip_joint + 1) : "null") +
              ", \"t_s\": " + Number(static_cast<double>(r.trip_tick) * 1e-3) +
              "}, \"limits\": \"study\"";
      if (r.study_fault_tick >= 0) {
        line += ", \"study_fault_t_s\": " + Number(static_cast<double>(r.study_fault_tick) * 1e-3);
      }
    } else {
      line += ", \"trip\": null, \"limits\": \"device\"";
    }
    if (!r.stability_json.empty()) line += ", \"stability\": " + r.stability_json;
    if (!r.apparent_mass_json.empty()) line += ", \"apparent_mass\": " + r.apparent_mass_json;
    line += "}";
  }
  line += "]";
  if (!unpowered_mass_json.empty()) line += ", \"unpowered_apparent_mass\": " + unpowered_mass_json;
  line += "}";
  return line;
}

TuneResult TuneOnSweep(const Sweep& sweep, ControllerKind controller,
                       const SweepObjective& objective, int budget, std::uint64_t seed,
                       int threads) {
  std::vector<SweepCase> cases;
  for (std::size_t i = 0; i < sweep.count; ++i) cases.push_back(MakeCase(sweep, i));
  return TuneWith(controller, budget, seed,
                  [&](const control::ControllerParams<double, 5>& params) {
                    std::vector<double> values(cases.size());
                    std::vector<int> tripped(cases.size());
                    Parallel(cases.size(), threads, [&](std::size_t i) {
                      const CaseRun run = RunCase(cases[i].scenario, controller, params);
                      values[i] = run.finite ? MetricOf(run.metrics, objective.metric)
                                             : std::numeric_limits<double>::infinity();
                      tripped[i] = run.trip_tick >= 0 ? 1 : 0;
                    });
                    return TuneScore{std::accumulate(tripped.begin(), tripped.end(), 0),
                                     Statistic(values, objective.stat)};
                  });
}

std::string ShardFileName(std::size_t shard, std::size_t shards) {
  return "shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".jsonl";
}

std::string RunShard(const ShardOptions& options) {
  if (options.shards < 1 || options.shard >= options.shards) {
    throw SweepError("--shard: K/N needs 0 <= K < N");
  }
  const Sweep sweep = LoadSweep(options.sweep_path);
  std::vector<std::size_t> indices;
  for (std::size_t i = options.shard; i < sweep.count; i += options.shards) indices.push_back(i);
  std::vector<std::string> lines(indices.size());
  control::ControllerParams<double, 5> params;
  ApplyLawOptions(options.law, &params);
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto start = std::chrono::steady_clock::now();
  Parallel(indices.size(), options.threads, [&](std::size_t k) {
    const SweepCase c = MakeCase(sweep, indices[k]);
    std::vector<CaseRun> runs;
    for (const ControllerKind kind : sweep.controllers) {
      runs.push_back(RunCase(c.scenario, kind, params));
      runs.back().stability_json = StabilityJson(AnalyseStability(c.scenario, kind, params), false);
      if (sweep.apparent_mass) {  // of the law the runs use
        TransparencySubject subject = ParseSubject(control::ControllerName(kind));
        subject.params = params;
        runs.back().apparent_mass_json = ApparentMassJson(MeasureApparentMass(c.scenario, subject));
      }
    }
    const std::string unpowered =
        sweep.apparent_mass
            ? ApparentMassJson(MeasureApparentMass(c.scenario, ParseSubject("unpowered")))
            : std::string();
    lines[k] = CaseJson(sweep, c, runs, unpowered);
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (done % (indices.size() / 10 + 1) == 0 || done == indices.size()) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "sweep: shard %zu/%zu: %zu of %zu cases (%.1f s)\n", options.shard,
                   options.shards, done, indices.size(), seconds);
    }
  });
  std::filesystem::create_directories(options.out_dir);
  const std::string path = options.out_dir + "/" + ShardFileName(options.shard, options.shards);
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    if (!out) throw SweepError(partial + ": cannot write");
    out << "{\"sweep\": " << Quoted(sweep.name) << ", \"fingerprint\": \"" << sweep.fingerprint
        << "\", \"count\": " << sweep.count << ", \"shard\": " << options.shard
        << ", \"shards\": " << options.shards;
    if (options.law.inertia_factor >= 0) {
      out << ", \"inertia_factor\": " << ExactNumber(options.law.inertia_factor);
    }
    if (options.law.force_cutoff_hz >= 0) {
      out << ", \"force_cutoff_hz\": " << ExactNumber(options.law.force_cutoff_hz);
    }
    if (!options.law.passivity_layer) out << ", \"passivity_layer\": false";
    if (!options.law.oscillation_monitor) out << ", \"oscillation_monitor\": false";
    out << ", \"controllers\": [";
    for (std::size_t i = 0; i < sweep.controllers.size(); ++i) {
      out << (i > 0 ? ", \"" : "\"") << control::ControllerName(sweep.controllers[i]) << "\"";
    }
    out << "], \"parameters\": [";
    for (std::size_t i = 0; i < sweep.parameters.size(); ++i) {
      out << (i > 0 ? ", \"" : "\"")
          << SweepParameterNames()[static_cast<std::size_t>(sweep.parameters[i].id)] << "\"";
    }
    out << "]}\n";
    for (const std::string& line : lines) out << line << "\n";
    out.flush();
    if (!out) throw SweepError(partial + ": write failed");
  }
  std::filesystem::rename(partial, path);
  return path;
}

}  // namespace exo::study
