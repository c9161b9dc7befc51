// SPDX-License-Identifier: MIT
#include "paper.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "closed_loop.hpp"
#include "feel.hpp"
#include "parallel.hpp"
#include "report.hpp"
#include "tuner.hpp"

namespace exo::study {
namespace {

using control::ControllerKind;

// The paper's Tables 1-3 (ISE, ITSE, CE, ACM), in the paper's row order.
struct PaperRow {
  ControllerKind controller;
  double ise, itse, ce, acm;
};
const std::map<std::string, std::vector<PaperRow>> kPaperTables = {
    {"s1",
     {{ControllerKind::kSmc, 3.6057, 4.4902, 328947.46, 9.7446e-2},
      {ControllerKind::kFitsmc, 3.6318, 3.3252, 11887.85, 7.1734e-3},
      {ControllerKind::kPassivity, 1.7971, 0.8160, 9324.22, 5.1365e-3},
      {ControllerKind::kAfsmc, 1.8780, 0.8870, 8864.85, 6.2304e-3},
      {ControllerKind::kAfitsmcPaper, 0.9736, 0.2467, 6364.05, 4.6420e-3}}},
    {"s2",
     {{ControllerKind::kSmc, 27.9928, 34.9739, 355072.23, 2.8333e-1},
      {ControllerKind::kFitsmc, 27.4683, 24.9798, 18014.46, 1.2015e-1},
      {ControllerKind::kPassivity, 13.7801, 6.2462, 16452.17, 4.6911e-2},
      {ControllerKind::kAfsmc, 11.6541, 5.351, 15870.17, 4.0411e-2},
      {ControllerKind::kAfitsmcPaper, 6.3747, 1.5118, 14752.64, 3.9870e-2}}},
    {"s3",
     {{ControllerKind::kSmc, 19.4530, 24.2301, 37453.27, 2.7861e-1},
      {ControllerKind::kFitsmc, 18.5312, 19.3240, 23721.07, 1.2130e-1},
      {ControllerKind::kPassivity, 11.3478, 9.2301, 13786.87, 4.3542e-2},
      {ControllerKind::kAfsmc, 10.0720, 8.6737, 12703.57, 3.9340e-2},
      {ControllerKind::kAfitsmcPaper, 5.5834, 2.2137, 9721.46, 3.5341e-2}}},
};

const char* const kScenarios[] = {"s1", "s2", "s3"};

struct Job {
  std::string scenario;
  ControllerKind controller;
  bool tuned;
  RunResult result;
};

std::string Fmt(double v) {
  char b[32];
  if (v != 0 && (std::fabs(v) < 1e-3 || std::fabs(v) >= 1e5)) {
    std::snprintf(b, sizeof b, "%.4e", v);
  } else {
    std::snprintf(b, sizeof b, "%.4f", v);
  }
  return b;
}

std::string Percent(double baseline, double ours) {
  if (!(baseline > 0)) {
    return "—";
  }
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f %%", 100.0 * (baseline - ours) / baseline);
  return b;
}

double Metric(const Metrics& m, int which) {
  return which == 0 ? m.ise : which == 1 ? m.itse : which == 2 ? m.ce : m.acm;
}
double Metric(const PaperRow& r, int which) {
  return which == 0 ? r.ise : which == 1 ? r.itse : which == 2 ? r.ce : r.acm;
}
const char* const kMetricNames[] = {"ISE", "ITSE", "CE", "ACM"};

}  // namespace

int RunPaperStudy(const PaperOptions& options) {
  std::map<std::string, Scenario> scenarios;
  for (const char* name : {"s1", "s2", "s3", "tune"}) {
    scenarios[name] = LoadScenario(options.scenarios_dir + "/" + name + ".toml");
  }
  std::filesystem::create_directories(options.out_dir);
  if (options.feel_only) {
    std::ofstream(options.out_dir + "/results.md")
        << RunPaperFeel({scenarios["s1"], scenarios["s2"], scenarios["s3"]}, options.out_dir,
                        options.threads, options.plots);
    return 0;
  }
  std::mutex print;

  // 1. The same search, the same budget, on the tuning scenario only.
  std::vector<TuneResult> tuned(std::size(control::kAllControllers));
  Parallel(tuned.size(), options.threads, [&](std::size_t i) {
    tuned[i] = Tune(scenarios["tune"], control::kAllControllers[i], options.tune_budget, 1000 + i);
    std::lock_guard<std::mutex> lock(print);
    std::printf("tune: %-10s %d evaluations, objective %.5g (defaults %.5g)\n",
                control::ControllerName(tuned[i].controller), tuned[i].evaluations,
                tuned[i].objective, tuned[i].default_objective);
    std::fflush(stdout);
  });

  // 2. Every controller on s1-s3, with default and with tuned gains.
  std::vector<Job> jobs;
  for (const char* s : kScenarios) {
    for (const auto kind : control::kAllControllers) {
      jobs.push_back({s, kind, false, {}});
      jobs.push_back({s, kind, true, {}});
    }
  }
  std::atomic<int> done{0};
  bool all_finite = true;
  Parallel(jobs.size(), options.threads, [&](std::size_t i) {
    Job& job = jobs[i];
    RunOptions run;
    run.controller = job.controller;
    run.study_limits = true;
    if (job.tuned) {
      for (const auto& t : tuned) {
        if (t.controller == job.controller) run.params = t.params;
      }
    }
    job.result = RunInProcess(scenarios[job.scenario], run);
    const std::string name =
        std::string(control::ControllerName(job.controller)) + (job.tuned ? "-tuned" : "");
    const std::string dir = options.out_dir + "/runs/" + job.scenario + "/" + name;
    std::filesystem::create_directories(dir);
    WriteTimeSeries(dir + "/timeseries.csv", job.result.samples);
    WriteMetricsJson(dir + "/metrics.json", job.scenario, control::ControllerName(job.controller),
                     job.result);
    if (options.plots) {
      (void)WritePlots(dir, job.scenario + " / " + name);
    }
    job.result.samples.clear();
    std::lock_guard<std::mutex> lock(print);
    all_finite = all_finite && job.result.finite;
    std::printf("run %2d/%zu: %s %-17s ise %.5g acm %.5g chatter %.5g\n", ++done, jobs.size(),
                job.scenario.c_str(), name.c_str(), job.result.metrics.ise, job.result.metrics.acm,
                job.result.metrics.chatter);
    std::fflush(stdout);
  });

  auto find = [&](const std::string& s, ControllerKind k, bool t) -> const Metrics& {
    for (const Job& j : jobs) {
      if (j.scenario == s && j.controller == k && j.tuned == t) return j.result.metrics;
    }
    throw std::logic_error("missing run");
  };

  // 3. results.md
  std::ostringstream md;
  md << "# Results: the paper's scenarios on the exo-zf plant\n\n"
     << "Generated by `exo-study paper` (docs/results.md explains the setup). Plant: the 5-DOF "
        "chain with "
        "gearbox friction, reflected rotor inertia and inertial parameters the controllers do not "
        "know, the "
        "hand behind a 2 kN/m cuff, the paper's f_e(t) as the hand's voluntary force, 1 kHz "
        "control over "
        "the CAN codecs, sensor noise 0.02 N. Metrics from the plant's ground truth: ISE = ∫eᵀe "
        "dt, "
        "ITSE = ∫t eᵀe dt, CE = ∫uᵀu dt, ACM = RMS|e| (eq. 84 with x_d = 0), chatter = Σ|Δu|/T; "
        "e = Jᵀf_c [N m].\n\n"
     << "Limits: every run here uses the study's limits (`StudyDevice()`: the device's position, "
        "velocity, saturation and torque-rate checks and its virtual walls off), which the "
        "paper's gains need; each run's metrics.json says `\"limits\": \"study\"`. "
        "`exo-study run` and `exo-study endurance` use the device's own (docs/safety.md).\n\n"
     << "Tuning: every controller with gains got the same log-uniform random search, "
     << options.tune_budget
     << " evaluations on `tune.toml` (none of s1-s3), objective ISE + 1e-5·chatter.\n\n";
  for (const char* s : kScenarios) {
    md << "## " << s << ": " << scenarios[s].description << "\n\n"
       << "| controller | ISE | ITSE | CE | ACM | chatter [N m/s] | peak \\|f_c\\| [N] | paper ISE "
          "| paper ITSE | paper CE | paper ACM |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto kind : control::kAllControllers) {
      for (const bool t : {false, true}) {
        const Metrics& m = find(s, kind, t);
        md << "| " << control::ControllerName(kind) << (t ? " (tuned)" : "") << " | " << Fmt(m.ise)
           << " | " << Fmt(m.itse) << " | " << Fmt(m.ce) << " | " << Fmt(m.acm) << " | "
           << Fmt(m.chatter) << " | " << Fmt(m.peak_force) << " |";
        const PaperRow* paper = nullptr;
        for (const PaperRow& r : kPaperTables.at(s)) {
          if (r.controller == kind) paper = &r;
        }
        if (paper != nullptr && !t) {
          md << " " << Fmt(paper->ise) << " | " << Fmt(paper->itse) << " | " << Fmt(paper->ce)
             << " | " << Fmt(paper->acm) << " |\n";
        } else {
          md << " | | | |\n";
        }
      }
    }
    md << "\nImprovement of AFITSMC over each baseline, (baseline − AFITSMC)/baseline (ours with "
          "the paper's gains; "
          "ours with tuned gains; the paper's, from its table):\n\n"
       << "| baseline | ISE | ITSE | CE | ACM |\n|---|---|---|---|---|\n";
    for (const PaperRow& r : kPaperTables.at(s)) {
      if (r.controller == ControllerKind::kAfitsmcPaper) continue;
      md << "| " << control::ControllerName(r.controller) << " |";
      for (int w = 0; w < 4; ++w) {
        const PaperRow& paper_afitsmc = kPaperTables.at(s).back();
        md << " "
           << Percent(Metric(find(s, r.controller, false), w),
                      Metric(find(s, ControllerKind::kAfitsmcPaper, false), w))
           << "; "
           << Percent(Metric(find(s, r.controller, true), w),
                      Metric(find(s, ControllerKind::kAfitsmcPaper, true), w))
           << "; " << Percent(Metric(r, w), Metric(paper_afitsmc, w)) << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
  // Where the paper's ranking holds: AFITSMC best of the paper's five, per metric and scenario.
  md << "## Where the paper's ranking holds\n\n";
  const ControllerKind paper_five[] = {ControllerKind::kSmc, ControllerKind::kFitsmc,
                                       ControllerKind::kPassivity, ControllerKind::kAfsmc,
                                       ControllerKind::kAfitsmcPaper};
  for (const bool t : {false, true}) {
    md << "With " << (t ? "tuned gains" : "the paper's gains") << ":\n\n";
    for (const char* s : kScenarios) {
      for (int w = 0; w < 4; ++w) {
        ControllerKind best = ControllerKind::kAfitsmcPaper;
        for (const auto k : paper_five) {
          if (Metric(find(s, k, t), w) < Metric(find(s, best, t), w)) best = k;
        }
        const bool holds = best == ControllerKind::kAfitsmcPaper;
        md << "- " << s << ", " << kMetricNames[w] << ": "
           << (holds ? "holds: AFITSMC is lowest of the paper's five controllers"
                     : std::string("does not hold: ") + control::ControllerName(best) +
                           " is lower than AFITSMC")
           << ".";
        const Metrics& floor = find(s, ControllerKind::kGravity, t);
        if (w == 0) {
          md << " Against gravity compensation alone (ISE " << Fmt(floor.ise) << "): AFITSMC "
             << Percent(floor.ise, find(s, ControllerKind::kAfitsmcPaper, t).ise)
             << ", the admittance reference "
             << Percent(floor.ise, find(s, ControllerKind::kAdmittance, t).ise)
             << " (reduction of ISE).";
        }
        md << "\n";
      }
    }
    md << "\n";
  }
  md << "## Tuned gains\n\n| controller | evaluations | objective (defaults → tuned) | gains "
        "|\n|---|---|---|---|\n";
  for (const TuneResult& t : tuned) {
    md << "| " << control::ControllerName(t.controller) << " | " << t.evaluations << " | "
       << Fmt(t.default_objective) << " → " << Fmt(t.objective) << " |";
    for (const auto& [name, value] : t.gains) {
      md << " " << name << " = " << (std::isnan(value) ? std::string("default") : Fmt(value))
         << ";";
    }
    md << " |\n";
  }
  // 4. What each controller feels like at each scenario's pose (feel.hpp).
  md << "\n"
     << RunPaperFeel({scenarios["s1"], scenarios["s2"], scenarios["s3"]}, options.out_dir,
                     options.threads, options.plots);
  std::ofstream(options.out_dir + "/results.md") << md.str();
  std::printf("paper: wrote %s/results.md and %zu runs under %s/runs\n", options.out_dir.c_str(),
              jobs.size(), options.out_dir.c_str());
  return all_finite ? 0 : 1;
}

}  // namespace exo::study
