// SPDX-License-Identifier: MIT
// exo-study: closed-loop runs of the firmware against the plant, in process.
//   exo-study run --scenario FILE --controller NAME --out DIR [--scalar double|float|fixed]
//       [--duration S] [--candump FILE] [--force-cutoff-hz HZ]
//       timeseries.csv, metrics.json and plots (PNG, via gnuplot) in DIR
//   exo-study compare A B [--tolerance 0.01] [--frame-ticks 1000]
//       two runs' metrics.json (ise, ce, max_command_nm) and frames.candump side by side; exit 1
//       if a metric differs by more than the tolerance or a frame differs
//   exo-study paper --out DIR [--scenarios DIR] [--budget N] [--threads N] [--no-plots]
//       [--feel-only]
//       every controller on s1-s3 with default and tuned gains; DIR/results.md, and the apparent
//       mass at s1-s3's poses (DIR/apparent_mass.json, DIR/bode-s1.png ...; --feel-only: that
//       alone)
//   exo-study endurance --out DIR [--scenario FILE] [--threads N] [--csv-every N] [--no-plots]
//       every controller on a long scenario with the device's limits; DIR/summary.md and plots
//   exo-study sweep --sweep FILE --out DIR [--shard K/N] [--threads N] [--inertia-factor K]
//       [--force-cutoff-hz HZ] [--no-passivity-layer] [--no-oscillation-monitor]
//       cases K, K+N, ... of a population sweep; DIR/shard-K-of-N.jsonl
//   exo-study sweep --sweep FILE --case I --controller NAME --out DIR [--inertia-factor K]
//       [--force-cutoff-hz HZ] [--no-passivity-layer] [--no-oscillation-monitor]
//       case I of a sweep in full, as `run` writes it
//   exo-study merge --out DIR SHARD...
//       checks the shards, writes DIR/cases.jsonl, DIR/summary.md and plots
//   exo-study transparency --controller NAME --scenario FILE --out DIR [--no-references]
//       [--amplitude N] [--no-linearity] [--no-breakaway]
//       (or --sweep FILE --case I for a sweep case's pose)
//       apparent mass, damping, stiffness, breakaway force per axis at the scenario's pose;
//       DIR/transparency.json, DIR/transparency.md, DIR/bode.png (against unpowered and gravity)
//   exo-study walls --scenario FILE --out DIR [--controller NAME]... [--joint J]...
//       [--device FILE] [--verbose]
//       the stiffest virtual wall each controller renders on each joint (1-5) without an
//       oscillation above 0.05 rad/s peak-to-peak on any joint, and whether the device's wall
//       (its k from --device, default the compiled-in device) is stable; DIR/walls.json,
//       DIR/walls.md (default: every controller, every joint); --verbose: every run on stderr;
//       exit 1 if the device's wall oscillates for a shipped controller
//   exo-study stability (--scenario FILE | --sweep FILE [--case I]) [--controller NAME]...
//       [--inertia-factor K] [--force-cutoff-hz HZ] --out DIR
//       the closed loop linearised at the start pose: DIR/stability.json (every eigenvalue)
//   exo-study stability --sweep FILE --out DIR [--shard K/N] [--controller NAME]...
//       the same for cases K, K+N, ...: DIR/stability-shard-K-of-N.jsonl
//   exo-study stability --merge --out DIR [--trips CASES.jsonl] SHARD...
//       DIR/stability.jsonl, DIR/summary.md and its plot; with a sweep's cases.jsonl, the
//       confusion matrix of "unstable" against its trips
//   exo-study tune (--scenario FILE | --sweep FILE [--objective STAT:METRIC]) --controller NAME
//       the fairness tuner alone; prints the tuned gains
// Exit status 0 on success, 2 on bad usage or a bad scenario file, 1 if a run fails.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "closed_loop.hpp"
#include "compare.hpp"
#include "endurance.hpp"
#include "exo/boards/device_file.hpp"
#include "exo/scenario/scenario.hpp"
#include "paper.hpp"
#include "report.hpp"
#include "stability.hpp"
#include "sweep.hpp"
#include "transparency.hpp"
#include "tuner.hpp"
#include "walls.hpp"

namespace {

// SIGINT/SIGTERM end a run at the next tick: the firmware's safe stop goes out, the logs are
// written, and the status says it was interrupted (130).
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) {
  g_stop = 1;
}

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

exo::control::ControllerKind ParseController(const std::string& name) {
  exo::control::ControllerKind kind{};
  if (!exo::control::ParseControllerName(name.c_str(), &kind)) {
    throw UsageError(
        "--controller: unknown controller '" + name +
        "' (smc, fitsmc, afitsmc, afitsmc-paper, passivity, afsmc, gravity, admittance)");
  }
  return kind;
}

// "K/N" with 0 <= K < N.
void ParseShard(const std::string& text, std::size_t* shard, std::size_t* shards) {
  const std::size_t slash = text.find('/');
  const auto digits = [](const std::string& part) {
    return !part.empty() && part.size() < 8 &&
           part.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !digits(text.substr(0, slash)) ||
      !digits(text.substr(slash + 1))) {
    throw UsageError("--shard '" + text + "': expected K/N, as in 3/8");
  }
  *shard = std::stoul(text.substr(0, slash));
  *shards = std::stoul(text.substr(slash + 1));
  if (*shards == 0 || *shard >= *shards) {
    throw UsageError("--shard '" + text + "': K must lie in 0 to N - 1");
  }
}

int Run(const exo::study::Scenario& scenario, const std::string& controller, const std::string& out,
        const std::string& truth, const std::string& scalar, int csv_every, bool study_limits,
        const std::string& device_path, const std::string& candump = "",
        const exo::study::LawOptions& law = {}) {
  exo::study::RunOptions options;
  options.controller = ParseController(controller);
  if (!law.IsDefault() && scalar != "double") {  // the options set double parameters only
    throw UsageError(
        "the law's options (--force-cutoff-hz; with sweep --case also --inertia-factor "
        "and --no-passivity-layer) run in double only");
  }
  exo::study::ApplyLawOptions(law, &options.params);
  options.scalar = scalar == "fixed" ? exo::study::RunScalar::kFixed
                                     : (scalar == "float" ? exo::study::RunScalar::kFloat
                                                          : exo::study::RunScalar::kDouble);
  options.truth_path = truth;
  options.candump_path = candump;
  if (!device_path.empty()) {
    options.device = exo::boards::LoadDevice(device_path);
  }
  options.study_limits = study_limits;
  options.end_at_fault = !study_limits;
  options.stop_flag = &g_stop;
  options.sample_every = csv_every;
  // Runs longer than 30 s report their progress every tenth of the run, on stderr.
  const auto total_ticks = static_cast<std::uint32_t>(std::llround(scenario.duration_s * 1000.0));
  std::uint32_t done_ticks = 0;
  if (scenario.duration_s > 30) {
    options.on_tick = [&](const exo::app::TickReport&, const exo::plant::PlantPeer&) {
      ++done_ticks;
      if (done_ticks % (total_ticks / 10 + 1) == 0) {
        std::fprintf(stderr, "run: %u %% (%.0f of %.0f s)\n", 100 * done_ticks / total_ticks,
                     done_ticks * 1e-3, scenario.duration_s);
      }
    };
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const auto start = std::chrono::steady_clock::now();
  const exo::study::RunResult result = exo::study::RunInProcess(scenario, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::create_directories(out);
  exo::study::WriteTimeSeries(out + "/timeseries.csv", result.samples);
  exo::study::WriteMetricsJson(out + "/metrics.json", scenario.name, controller, result);
  const bool plotted = exo::study::WritePlots(out, scenario.name + " / " + controller);
  std::printf(
      "run: %s %s: ise %.6g itse %.6g ce %.6g acm %.6g chatter %.6g rms_force %.4g peak_force %.4g "
      "(%u ticks in %.2f s)\n",
      scenario.name.c_str(), controller.c_str(), result.metrics.ise, result.metrics.itse,
      result.metrics.ce, result.metrics.acm, result.metrics.chatter, result.metrics.rms_force,
      result.metrics.peak_force, result.ticks, seconds);
  std::printf("run: wrote %s/timeseries.csv, %s/metrics.json%s\n", out.c_str(), out.c_str(),
              plotted ? ", force.png, torque.png, surface.png" : " (no plots: gnuplot not found)");
  if (result.fault_tick >= 0) {
    std::printf("run: supervisor fault at tick %ld: %s%s%s (the run ends there)\n",
                result.fault_tick, exo::app::FaultCauseName(result.fault_cause),
                result.fault_joint >= 0 ? ", joint " : "",
                result.fault_joint >= 0 ? std::to_string(result.fault_joint + 1).c_str() : "");
  }
  if (result.interrupted) {
    std::printf("run: interrupted after %u ticks (actuators stopped, logs written)\n",
                result.ticks);
    return 130;
  }
  return result.finite ? 0 : 1;
}

// `a` against `b` (the reference): the metrics, then the frames of the first `frame_ticks` ticks.
int Compare(const std::string& a, const std::string& b, double tolerance, long frame_ticks) {
  bool ok = true;
  for (const auto& d : exo::study::CompareMetrics(a + "/metrics.json", b + "/metrics.json",
                                                  {"ise", "ce", "max_command_nm"})) {
    const bool within = d.relative <= tolerance;
    ok = ok && within;
    std::printf("compare: %-14s %.9g vs %.9g: %.3g %% %s\n", d.key.c_str(), d.a, d.b,
                100 * d.relative, within ? "ok" : "beyond the tolerance");
  }
  if (frame_ticks > 0) {
    const auto frames =
        exo::study::CompareFrames(a + "/frames.candump", b + "/frames.candump", frame_ticks);
    std::printf(
        "compare: frames of %ld ticks: %ld compared, %ld equal, %ld differ in the torque field "
        "only (at most %d LSB), %ld otherwise\n",
        frame_ticks, frames.frames, frames.equal, frames.torque_only, frames.max_torque_lsb,
        frames.other);
    for (const std::string& line : frames.first_differences) {
      std::printf("compare:   %s\n", line.c_str());
    }
    ok = ok && frames.frames > 0 && frames.equal == frames.frames;
  }
  std::printf("compare: %s\n", ok ? "same" : "DIFFERENT");
  return ok ? 0 : 1;
}

// The transparency benchmark: the controller, and unless told otherwise the unpowered device and
// gravity compensation as the references of the Bode plots and the table.
int Transparency(const exo::study::Scenario& scenario, const std::string& controller,
                 const std::string& out, const exo::study::TransparencyOptions& options,
                 bool references) {
  exo::study::TransparencySubject subject;
  try {
    subject = exo::study::ParseSubject(controller);
  } catch (const std::invalid_argument& error) {
    throw UsageError(std::string("--controller: ") + error.what());
  }
  std::filesystem::create_directories(out);
  std::vector<exo::study::TransparencyResult> results;
  results.push_back(exo::study::MeasureTransparency(scenario, subject, options));
  exo::study::WriteTransparencyJson(out + "/transparency.json", results[0], options);
  if (references) {
    exo::study::TransparencyOptions quick = options;
    quick.check_linearity = false;
    for (const char* name : {"unpowered", "gravity"}) {
      if (controller != name) {
        results.push_back(
            exo::study::MeasureTransparency(scenario, exo::study::ParseSubject(name), quick));
      }
    }
  }
  exo::study::WriteTransparencyTable(out + "/transparency.md", results);
  const bool plotted = exo::study::WriteBodePlots(out, results);
  const exo::study::TransparencyResult& r = results[0];
  for (int a = 0; a < 3; ++a) {
    const auto& x = r.axes[a];
    std::printf(
        "transparency: %s %s axis %c: mass %.4g kg (model %.4g, 2x amplitude %.4g), damping %.4g "
        "N s/m, stiffness %.4g N/m, breakaway %.3g N, coherence min %.4f\n",
        scenario.name.c_str(), controller.c_str(), "xyz"[a], x.apparent_mass_kg, r.model_mass(a, a),
        x.mass_2x_kg, x.damping_nsm, x.stiffness_nm, x.breakaway_n, x.coherence_min);
  }
  std::printf("transparency: %s (line amplitude %.3g N, peak %.3g N), %.2f s%s%s\n",
              r.linear ? "linear" : "NOT LINEAR within the tolerance", r.amplitude_n, r.peak_n,
              r.seconds, r.faulted ? ", tripped: " : "", r.faulted ? r.fault.c_str() : "");
  std::printf("transparency: wrote %s/transparency.json, %s/transparency.md%s\n", out.c_str(),
              out.c_str(), plotted ? ", bode.png" : " (no plots: gnuplot not found)");
  return r.faulted ? 1 : 0;
}

// The virtual walls: per controller and joint the bisection, a line each on stdout.
int Walls(const exo::study::Scenario& scenario,
          const std::vector<exo::control::ControllerKind>& controllers,
          const std::vector<int>& joints, const std::string& out, bool verbose,
          const std::string& device_path) {
  std::filesystem::create_directories(out);
  exo::study::WallOptions options;
  options.verbose = verbose;
  if (!device_path.empty()) options.device = exo::boards::LoadDevice(device_path);
  std::vector<exo::study::WallResult> results;
  const auto start = std::chrono::steady_clock::now();
  for (const exo::control::ControllerKind kind : controllers) {
    for (const int joint : joints) {
      results.push_back(exo::study::MeasureWall(scenario, kind, joint - 1, options));
      const exo::study::WallResult& r = results.back();
      std::printf(
          "walls: %s %s joint %d: k_max %s%.4g N m/rad (%d iterations, %.1f s); device k %.4g: "
          "%s (p-p %.3g rad/s on joint %d, ratio %.2f, depth %.3g rad, fault %s)%s%s\n",
          scenario.name.c_str(), r.controller.c_str(), joint,
          r.search.stable_at_high ? ">= " : (r.search.stable_at_low ? "" : "< "),
          r.search.stable_at_low ? r.k_max_nm_rad : options.search.low, r.search.iterations,
          r.seconds, static_cast<double>(options.device.walls.stiffness_nm_rad),
          r.stable_at_device_k                                                    ? "stable"
          : !r.device_trip.empty()                                                ? "TRIPS"
          : exo::study::WallCell(r, options).find("RUNAWAY") != std::string::npos ? "RUNAWAY"
                                                                                  : "OSCILLATES",
          r.at_device_k.figures.peak_to_peak_rad_s.empty()
              ? 0.0
              : r.at_device_k.figures.peak_to_peak_rad_s.back(),
          r.at_device_k.judged_joint + 1, r.at_device_k.figures.ratio, r.at_device_k.depth_rad,
          r.at_device_k.fault.c_str(),
          r.device_trip.empty() ? ""
                                : "; measured again with the study's limits, the device's "
                                  "trip: ",
          r.device_trip.c_str());
      std::fflush(stdout);
    }
  }
  exo::study::WriteWallsJson(out + "/walls.json", scenario.name, results, options);
  exo::study::WriteWallsTable(out + "/walls.md", scenario.name, results, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bool all_stable = true;
  for (const auto& r : results) all_stable = all_stable && r.stable_at_device_k;
  const int status = exo::study::WallsExitStatus(results);
  std::printf("walls: wrote %s/walls.json, %s/walls.md (%.1f s)%s%s\n", out.c_str(), out.c_str(),
              seconds, all_stable ? "" : "; the device's wall OSCILLATES somewhere",
              status != 0 ? ", for a shipped controller" : "");
  return status;
}

// One case: every controller's analysis, DIR/stability.json and a line each on stdout.
int Stability(const exo::study::Scenario& scenario,
              const std::vector<exo::control::ControllerKind>& controllers,
              const exo::control::ControllerParams<double, 5>& params, const std::string& out) {
  std::filesystem::create_directories(out);
  std::ofstream json(out + "/stability.json", std::ios::trunc);
  std::string name;  // a JSON string's content: the name comes from a file
  for (const char c : scenario.name) {
    if (c == '"' || c == '\\') name += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) name += c;
  }
  json << "{\"scenario\": \"" << name
       << "\", \"inertia_factor\": " << params.feedforward.inertia_factor << ", \"runs\": [";
  for (std::size_t k = 0; k < controllers.size(); ++k) {
    const exo::study::StabilityResult r =
        exo::study::AnalyseStability(scenario, controllers[k], params);
    json << (k > 0 ? ", " : "") << "{\"controller\": \"" << r.controller
         << "\", \"stability\": " << exo::study::StabilityJson(r, true) << "}";
    if (r.linearised == "none") {
      std::printf("stability: %s %s: %s\n", scenario.name.c_str(), r.controller.c_str(),
                  r.note.c_str());
    } else {
      std::printf(
          "stability: %s %s: %s, least damping ratio %.4g at %.4g Hz, spectral radius %.8f, "
          "%zu modes (%s)\n",
          scenario.name.c_str(), r.controller.c_str(), r.stable ? "stable" : "UNSTABLE",
          r.min_damping_ratio, r.frequency_hz, r.spectral_radius, r.modes.size(),
          r.linearised.c_str());
    }
  }
  json << "]}\n";
  std::printf("stability: wrote %s/stability.json\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-study: closed-loop zero-force runs of the exo-zf firmware against the plant"};
  app.require_subcommand(1);
  std::string scenario, controller, out, truth;
  CLI::App* run = app.add_subcommand("run", "One scenario with one controller");
  run->add_option("--scenario", scenario, "Scenario file (TOML)")->required();
  run->add_option("--controller", controller,
                  "smc|fitsmc|afitsmc|afitsmc-paper|passivity|afsmc|gravity|admittance")
      ->required();
  run->add_option("--out", out, "Output directory")->required();
  run->add_option("--truth", truth, "Also write the plant's ground-truth log (CSV) here");
  std::string scalar = "double";
  run->add_option("--scalar", scalar,
                  "The firmware's scalar: double, float (Cortex-M4F) or fixed (Q11.20, Cortex-M3)")
      ->check(CLI::IsMember({"double", "float", "fixed"}));
  int csv_every = 1;
  run->add_option("--csv-every", csv_every,
                  "Write every Nth tick to timeseries.csv (metrics still use every tick)")
      ->check(CLI::Range(1, 1000000));
  std::string device_path;
  run->add_option("--device", device_path,
                  "Device description (TOML; default: the compiled-in device)");
  double run_duration_s = 0;
  run->add_option("--duration", run_duration_s,
                  "Run this long instead of the scenario's duration [s]")
      ->check(CLI::Range(0.001, 86400.0));
  std::string candump;
  run->add_option("--candump", candump,
                  "Log every frame the plant receives here (candump -L, as exo-plant --candump)");
  double force_cutoff_hz = -1;
  run->add_option("--force-cutoff-hz", force_cutoff_hz,
                  "The cuff force's low-pass corner [Hz] (default: the parameters' own, off)")
      ->check(CLI::Range(0.0, 400.0));
  bool study_limits = false;
  run->add_flag("--study-limits", study_limits,
                "The device's motion checks and walls off, for the paper's gains (metrics.json "
                "says limits: study)");
  CLI::App* compare = app.add_subcommand(
      "compare", "Two runs side by side: metrics within a tolerance, frames bit for bit");
  std::vector<std::string> compare_dirs;
  double tolerance = 0.01;
  long frame_ticks = 1000;
  compare->add_option("runs", compare_dirs, "Two output folders: metrics.json, frames.candump")
      ->required()
      ->expected(2);
  compare
      ->add_option("--tolerance", tolerance,
                   "Largest relative difference of ise, ce, max_command_nm")
      ->check(CLI::Range(0.0, 1.0));
  compare->add_option("--frame-ticks", frame_ticks, "Compare the frames of this many ticks")
      ->check(CLI::NonNegativeNumber);
  exo::study::PaperOptions paper_options;
  CLI::App* paper =
      app.add_subcommand("paper", "Every controller on s1-s3, default and tuned gains, results.md");
  paper->add_option("--out", paper_options.out_dir, "Output directory")->required();
  paper->add_option("--scenarios", paper_options.scenarios_dir,
                    "Directory with s1.toml s2.toml s3.toml tune.toml");
  paper->add_option("--budget", paper_options.tune_budget, "Tuner evaluations per controller")
      ->check(CLI::Range(1, 10000));
  paper->add_option("--threads", paper_options.threads, "Worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  bool no_plots = false;
  paper->add_flag("--no-plots", no_plots, "Skip the PNG plots");
  paper->add_flag("--feel-only", paper_options.feel_only,
                  "Only the apparent mass at s1-s3's poses and its Bode figures (no tuning, runs)");
  exo::study::EnduranceOptions endurance_options;
  CLI::App* endurance = app.add_subcommand(
      "endurance", "Every controller on a long scenario with the device's limits, summary.md");
  endurance->add_option("--out", endurance_options.out_dir, "Output directory")->required();
  endurance->add_option("--scenario", endurance_options.scenario_path, "Scenario file (TOML)");
  endurance->add_option("--threads", endurance_options.threads, "Worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  endurance
      ->add_option("--csv-every", endurance_options.csv_every,
                   "Write every Nth tick to each timeseries.csv")
      ->check(CLI::Range(1, 1000000));
  endurance->add_flag("--no-plots", no_plots, "Skip the PNG plots");
  std::string endurance_device;
  endurance->add_option("--device", endurance_device,
                        "Device description (TOML; default: the compiled-in device)");
  exo::study::ShardOptions shard_options;
  std::string shard_text = "0/1";
  long case_index = -1;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "One shard of a population sweep (JSON lines), or one of its cases in full");
  sweep->add_option("--sweep", shard_options.sweep_path, "Sweep file (TOML)")->required();
  sweep->add_option("--out", shard_options.out_dir, "Output directory")->required();
  sweep->add_option("--shard", shard_text, "K/N: cases K, K+N, ... (default 0/1: every case)");
  sweep
      ->add_option("--threads", shard_options.threads,
                   "Worker threads (default 1: the engines run shards side by side; 0: one per "
                   "core)")
      ->check(CLI::Range(0, 256));
  CLI::Option* case_option =
      sweep->add_option("--case", case_index, "Run only this case, with --controller, in full")
          ->check(CLI::Range(0L, 9999999L));
  sweep->add_option("--controller", controller, "The controller of --case")->needs(case_option);
  sweep
      ->add_option("--inertia-factor", shard_options.law.inertia_factor,
                   "Every law's feed-forward inertia_factor, the wearable afitsmc's too (default: "
                   "the parameters' own)")
      ->check(CLI::Range(0.0, 10.0));
  sweep
      ->add_option("--force-cutoff-hz", shard_options.law.force_cutoff_hz,
                   "Every law's cuff-force low-pass corner [Hz], the wearable afitsmc's too "
                   "(default: the parameters' own, off)")
      ->check(CLI::Range(0.0, 400.0));
  bool no_passivity_layer = false;
  sweep->add_flag("--no-passivity-layer", no_passivity_layer,
                  "afitsmc without its passivity layer: the law the stability analysis linearises");
  bool no_oscillation_monitor = false;
  sweep->add_flag("--no-oscillation-monitor", no_oscillation_monitor,
                  "afitsmc without its oscillation monitor (its outside-layer gain stays: "
                  "docs/control.md, item 10)");
  bool case_study_limits = false;
  sweep
      ->add_flag("--study-limits", case_study_limits,
                 "With --case: the study's limits (where a sweep's metrics come from after a trip)")
      ->needs(case_option);
  exo::study::MergeOptions merge_options;
  CLI::App* merge = app.add_subcommand(
      "merge", "Checks a sweep's shards; writes cases.jsonl, summary.md and plots");
  merge->add_option("--out", merge_options.out_dir, "Output directory")->required();
  merge->add_option("shards", merge_options.shard_paths, "Shard files (shard-K-of-N.jsonl)")
      ->required();
  merge->add_flag("--no-plots", no_plots, "Skip the PNG plots");
  int budget = 30;
  std::string tune_sweep, objective_text = "p95:ise";
  int tune_threads = 0;
  CLI::App* tune =
      app.add_subcommand("tune", "The fairness tuner on one scenario, or on a sweep's cases");
  CLI::Option* tune_scenario = tune->add_option("--scenario", scenario, "Tuning scenario (TOML)");
  CLI::Option* tune_sweep_option =
      tune->add_option("--sweep", tune_sweep, "Tune on every case of this sweep file instead");
  tune_scenario->excludes(tune_sweep_option);
  tune->add_option("--objective", objective_text,
                   "With --sweep: STAT:METRIC, STAT median|mean|p95|worst, METRIC "
                   "ise|rms_force|peak_force|chatter|vibration (fewest trips first)")
      ->needs(tune_sweep_option);
  tune->add_option("--threads", tune_threads, "With --sweep: worker threads (0: one per core)")
      ->check(CLI::Range(0, 256));
  tune->add_option("--controller", controller, "Controller name")->required();
  tune->add_option("--budget", budget, "Evaluations")->check(CLI::Range(1, 10000));
  exo::study::TransparencyOptions transparency_options;
  std::string transparency_sweep;
  long transparency_case = -1;
  bool no_references = false, no_linearity = false, no_breakaway = false;
  CLI::App* transparency = app.add_subcommand(
      "transparency", "Apparent mass, damping, stiffness and breakaway force at the cuff");
  CLI::Option* transparency_scenario =
      transparency->add_option("--scenario", scenario, "Scenario file (TOML): its pose");
  CLI::Option* transparency_sweep_option =
      transparency->add_option("--sweep", transparency_sweep, "Sweep file (TOML), with --case");
  transparency_scenario->excludes(transparency_sweep_option);
  transparency->add_option("--case", transparency_case, "The sweep's case")
      ->needs(transparency_sweep_option)
      ->check(CLI::Range(0L, 9999999L));
  transparency
      ->add_option("--controller", controller,
                   "A firmware controller, unpowered, or host-gravity (the truth G(q) on the "
                   "plant)")
      ->required();
  transparency->add_option("--out", out, "Output directory")->required();
  transparency
      ->add_option("--amplitude", transparency_options.amplitude_n,
                   "Amplitude of each multisine line [N]")
      ->check(CLI::Range(1e-4, 10.0));
  transparency->add_flag("--no-references", no_references,
                         "Skip the unpowered and gravity references");
  transparency->add_flag("--no-linearity", no_linearity, "Skip the second-amplitude check");
  transparency->add_flag("--no-breakaway", no_breakaway, "Skip the breakaway ramps");
  std::vector<std::string> wall_controllers;
  std::vector<int> wall_joints;
  CLI::App* walls = app.add_subcommand(
      "walls",
      "The stiffest virtual wall each controller renders without an oscillation (exit 1 if the "
      "device's wall oscillates for a shipped controller)");
  walls->add_option("--scenario", scenario, "Scenario file (TOML): its pose")->required();
  walls->add_option("--out", out, "Output directory")->required();
  walls->add_option("--controller", wall_controllers, "Controllers (repeatable; default: all)");
  walls->add_option("--joint", wall_joints, "Joints 1-5 (repeatable; default: all)")
      ->check(CLI::Range(1, 5));
  bool walls_verbose = false;
  walls->add_flag("--verbose", walls_verbose, "Every run of the bisection on stderr");
  std::string walls_device;
  walls->add_option("--device", walls_device,
                    "Device description (TOML; its walls' k, b, w and limits; default: the "
                    "compiled-in device)");
  std::string stability_sweep, trips_path;
  std::vector<std::string> stability_controllers, stability_shards;
  long stability_case = -1;
  bool stability_merge = false;
  double inertia_factor = -1;
  std::string stability_shard = "0/1";
  CLI::App* stability = app.add_subcommand(
      "stability", "The coupled system linearised at the start pose: eigenvalues and damping");
  CLI::Option* stability_scenario =
      stability->add_option("--scenario", scenario, "Scenario file (TOML)");
  CLI::Option* stability_sweep_option =
      stability->add_option("--sweep", stability_sweep, "Sweep file (TOML): a shard of its cases");
  stability_scenario->excludes(stability_sweep_option);
  stability->add_option("--case", stability_case, "Only this case of the sweep, in full")
      ->needs(stability_sweep_option)
      ->check(CLI::Range(0L, 9999999L));
  stability->add_option("--shard", stability_shard, "K/N: cases K, K+N, ... (default 0/1)");
  stability->add_option("--controller", stability_controllers,
                        "Controllers (repeatable; default: the sweep's, or all)");
  stability
      ->add_option("--inertia-factor", inertia_factor,
                   "The feed-forward's inertia_factor (default: the parameters' own)")
      ->check(CLI::Range(0.0, 10.0));
  stability
      ->add_option("--force-cutoff-hz", force_cutoff_hz,
                   "The cuff force's low-pass corner [Hz] (default: the parameters' own, off)")
      ->check(CLI::Range(0.0, 400.0));
  stability->add_option("--out", out, "Output directory")->required();
  stability->add_flag("--merge", stability_merge, "Merge stability shards");
  stability->add_option("--trips", trips_path, "With --merge: a sweep's cases.jsonl");
  stability->add_option("shards", stability_shards, "With --merge: the shard files");
  try {
    app.parse(argc, argv);
    if (stability->parsed()) {
      if (stability_merge) {
        exo::study::StabilityMergeOptions stability_merge_options;
        stability_merge_options.out_dir = out;
        stability_merge_options.shard_paths = stability_shards;
        stability_merge_options.trips_path = trips_path;
        stability_merge_options.plots = true;
        exo::study::MergeStability(stability_merge_options);
        std::printf("stability: merged %zu shard files into %s/stability.jsonl and summary.md\n",
                    stability_shards.size(), out.c_str());
        return 0;
      }
      std::vector<exo::control::ControllerKind> kinds;
      for (const std::string& name : stability_controllers) kinds.push_back(ParseController(name));
      exo::control::ControllerParams<double, 5> params;
      exo::study::LawOptions law;
      law.inertia_factor = inertia_factor;
      law.force_cutoff_hz = force_cutoff_hz;
      exo::study::ApplyLawOptions(law, &params);
      if (!stability_sweep.empty() && stability_case < 0) {
        exo::study::StabilityShardOptions stability_options;
        stability_options.sweep_path = stability_sweep;
        stability_options.out_dir = out;
        stability_options.controllers = kinds;
        stability_options.params = params;
        ParseShard(stability_shard, &stability_options.shard, &stability_options.shards);
        std::printf("stability: wrote %s\n",
                    exo::study::RunStabilityShard(stability_options).c_str());
        return 0;
      }
      if (kinds.empty()) {
        kinds.assign(std::begin(exo::control::kAllControllers),
                     std::end(exo::control::kAllControllers));
      }
      if (!stability_sweep.empty()) {
        const exo::study::Sweep file = exo::study::LoadSweep(stability_sweep);
        if (static_cast<std::size_t>(stability_case) >= file.count) {
          throw UsageError("--case " + std::to_string(stability_case) + ": the sweep has " +
                           std::to_string(file.count) + " cases");
        }
        return Stability(
            exo::study::MakeCase(file, static_cast<std::size_t>(stability_case)).scenario, kinds,
            params, out);
      }
      if (scenario.empty()) throw UsageError("stability needs --scenario or --sweep");
      return Stability(exo::study::LoadScenario(scenario), kinds, params, out);
    }
    if (walls->parsed()) {
      std::vector<exo::control::ControllerKind> kinds;
      for (const std::string& name : wall_controllers) kinds.push_back(ParseController(name));
      if (kinds.empty()) {
        kinds.assign(std::begin(exo::control::kAllControllers),
                     std::end(exo::control::kAllControllers));
      }
      if (wall_joints.empty()) wall_joints = {1, 2, 3, 4, 5};
      return Walls(exo::study::LoadScenario(scenario), kinds, wall_joints, out, walls_verbose,
                   walls_device);
    }
    if (transparency->parsed()) {
      transparency_options.check_linearity = !no_linearity;
      transparency_options.breakaway = !no_breakaway;
      if (!transparency_sweep.empty()) {
        if (transparency_case < 0) throw UsageError("--sweep needs --case");
        const exo::study::Sweep file = exo::study::LoadSweep(transparency_sweep);
        if (static_cast<std::size_t>(transparency_case) >= file.count) {
          throw UsageError("--case " + std::to_string(transparency_case) + ": the sweep has " +
                           std::to_string(file.count) + " cases");
        }
        return Transparency(
            exo::study::MakeCase(file, static_cast<std::size_t>(transparency_case)).scenario,
            controller, out, transparency_options, !no_references);
      }
      if (scenario.empty()) throw UsageError("transparency needs --scenario or --sweep");
      return Transparency(exo::study::LoadScenario(scenario), controller, out, transparency_options,
                          !no_references);
    }
    if (run->parsed()) {
      exo::study::Scenario file = exo::study::LoadScenario(scenario);
      if (run_duration_s > 0) file.duration_s = run_duration_s;
      exo::study::LawOptions law;
      law.force_cutoff_hz = force_cutoff_hz;
      return Run(file, controller, out, truth, scalar, csv_every, study_limits, device_path,
                 candump, law);
    }
    if (compare->parsed()) {
      return Compare(compare_dirs[0], compare_dirs[1], tolerance, frame_ticks);
    }
    if (paper->parsed()) {
      paper_options.plots = !no_plots;
      return exo::study::RunPaperStudy(paper_options);
    }
    if (endurance->parsed()) {
      endurance_options.plots = !no_plots;
      if (!endurance_device.empty()) {
        endurance_options.device = exo::boards::LoadDevice(endurance_device);
      }
      return exo::study::RunEnduranceStudy(endurance_options);
    }
    if (sweep->parsed()) {
      shard_options.law.passivity_layer = !no_passivity_layer;
      shard_options.law.oscillation_monitor = !no_oscillation_monitor;
      if (case_index >= 0) {
        if (controller.empty()) throw UsageError("--case needs --controller");
        const exo::study::Sweep file = exo::study::LoadSweep(shard_options.sweep_path);
        if (static_cast<std::size_t>(case_index) >= file.count) {
          throw UsageError("--case " + std::to_string(case_index) + ": the sweep has " +
                           std::to_string(file.count) + " cases");
        }
        return Run(exo::study::MakeCase(file, static_cast<std::size_t>(case_index)).scenario,
                   controller, shard_options.out_dir, "", "double", 1, case_study_limits, "", "",
                   shard_options.law);
      }
      ParseShard(shard_text, &shard_options.shard, &shard_options.shards);
      const std::string path = exo::study::RunShard(shard_options);
      std::printf("sweep: wrote %s\n", path.c_str());
      return 0;
    }
    if (merge->parsed()) {
      merge_options.plots = !no_plots;
      exo::study::MergeShards(merge_options);
      std::printf("merge: %zu shard files; wrote %s/cases.jsonl and %s/summary.md\n",
                  merge_options.shard_paths.size(), merge_options.out_dir.c_str(),
                  merge_options.out_dir.c_str());
      return 0;
    }
    if (tune->parsed()) {
      const auto kind = ParseController(controller);
      if (scenario.empty() && tune_sweep.empty())
        throw UsageError("tune needs --scenario or --sweep");
      const auto result =
          tune_sweep.empty()
              ? exo::study::Tune(exo::study::LoadScenario(scenario), kind, budget, 1)
              : exo::study::TuneOnSweep(exo::study::LoadSweep(tune_sweep), kind,
                                        exo::study::ParseSweepObjective(objective_text), budget, 1,
                                        tune_threads);
      std::printf("tune: %s %d evaluations, objective %.6g (defaults %.6g)", controller.c_str(),
                  result.evaluations, result.objective, result.default_objective);
      if (!tune_sweep.empty()) {
        std::printf(", %s, trips %d (defaults %d)", objective_text.c_str(), result.trips,
                    result.default_trips);
      }
      std::printf("\n");
      for (const auto& [name, value] : result.gains) {
        std::printf("tune: %s = %.6g\n", name.c_str(), value);
      }
      return 0;
    }
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "exo-study: %s\nRun with --help for usage.\n", error.what());
    return 2;
  } catch (const UsageError& error) {
    std::fprintf(stderr, "exo-study: %s\n", error.what());
    return 2;
  } catch (const exo::boards::DeviceFileError& error) {
    std::fprintf(stderr, "exo-study: %s\n", error.what());
    return 2;
  } catch (const exo::study::SweepError& error) {
    std::fprintf(stderr, "exo-study: %s\n", error.what());
    return 2;
  } catch (const exo::study::ScenarioError& error) {
    std::fprintf(stderr, "exo-study: %s\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "exo-study: %s\n", error.what());
    return 1;
  }
  return 0;
}
