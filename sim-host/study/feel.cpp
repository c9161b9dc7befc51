// SPDX-License-Identifier: MIT
#include "feel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "parallel.hpp"
#include "sweep.hpp"

namespace exo::study {

namespace {
constexpr double kPi = 3.14159265358979323846;
const char* const kAxes[3] = {"x", "y", "z"};

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string Short(double v) {
  if (!std::isfinite(v)) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::ofstream OpenOut(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}
}  // namespace

TransparencyOptions QuickFeelOptions(int periods) {
  TransparencyOptions o;
  o.periods = periods;
  o.check_linearity = false;
  o.breakaway = false;
  return o;
}

ApparentMass ApparentMassOf(const TransparencyResult& r) {
  ApparentMass m;
  m.faulted = r.faulted;
  m.fault = r.fault;
  m.seconds = r.seconds;
  for (int a = 0; a < 3; ++a) {
    const AxisTransparency& x = r.axes[a];
    m.fitted_kg[a] = r.faulted ? std::nan("") : x.apparent_mass_kg;
    m.at_1hz_kg[a] = std::nan("");
    std::size_t best = x.f_hz.size();
    for (std::size_t l = 0; l < x.f_hz.size(); ++l) {
      if (best == x.f_hz.size() || std::abs(x.f_hz[l] - 1) < std::abs(x.f_hz[best] - 1)) best = l;
    }
    if (!r.faulted && best < x.f_hz.size()) {
      m.at_1hz_kg[a] = x.magnitude[best] / (2 * kPi * x.f_hz[best]);
    }
  }
  return m;
}

ApparentMass MeasureApparentMass(const Scenario& scenario, const TransparencySubject& subject,
                                 const TransparencyOptions& options) {
  return ApparentMassOf(MeasureTransparency(scenario, subject, options));
}

std::string ApparentMassJson(const ApparentMass& m) {
  std::string s = "{\"fitted_kg\": [";
  for (int a = 0; a < 3; ++a) s += (a > 0 ? ", " : "") + Num(m.fitted_kg[a]);
  s += "], \"at_1hz_kg\": [";
  for (int a = 0; a < 3; ++a) s += (a > 0 ? ", " : "") + Num(m.at_1hz_kg[a]);
  s += "]";
  if (m.faulted) s += ", \"fault\": \"" + m.fault + "\"";
  return s + "}";
}

namespace {

struct FeelJob {
  std::size_t scenario;
  TransparencySubject subject;
  TransparencyResult result;
  std::string study_limits_after;  // the trip with the device's limits, if it tripped
};

// Every subject's Bode data of one scenario, and (with gnuplot) one figure: |Z| and phase of the
// diagonal of the 3x3 Z per axis, every controller against the unpowered device.
bool WriteScenarioBode(const std::string& dir, const std::string& scenario,
                       const std::vector<const FeelJob*>& jobs, bool plots) {
  for (const FeelJob* job : jobs) {
    std::ofstream data = OpenOut(dir + "/bode-" + scenario + "-" + job->subject.name + ".dat");
    const TransparencyResult& r = job->result;
    data << "# " << scenario << " " << job->subject.name << ": f_hz |Z|x phase_x |Z|y phase_y |Z|z "
         << "phase_z [N s/m, deg]\n";
    for (std::size_t l = 0; l < r.axes[0].f_hz.size(); ++l) {
      data << r.axes[0].f_hz[l];
      for (int a = 0; a < 3; ++a)
        data << ' ' << r.axes[a].magnitude[l] << ' ' << r.axes[a].phase_deg[l];
      data << '\n';
    }
  }
  if (!plots || std::system("command -v gnuplot > /dev/null 2>&1") != 0) return false;
  const std::string script = dir + "/bode-" + scenario + ".gp";
  {
    std::ofstream gp = OpenOut(script);
    gp << "set terminal pngcairo size 1800,900 noenhanced\nset output '" << dir << "/bode-"
       << scenario << ".png'\nset multiplot layout 2,3 title 'apparent impedance at the cuff, "
       << scenario << " pose'\nset grid\nset logscale x\nset xlabel 'f [Hz]'\n"
       << "set lmargin 10\nset rmargin 2\n";
    for (int row = 0; row < 2; ++row) {
      for (int a = 0; a < 3; ++a) {
        gp << (row == 0 ? "set logscale y\nset ylabel '|Z| [N s/m]'\n"
                        : "unset logscale y\nset ylabel 'phase [deg]'\nset yrange [-180:180]\n")
           << (row == 0 && a == 0 ? "set key left top font ',8' opaque box\n" : "unset key\n")
           << "set title '" << (row == 0 ? "|Z| " : "phase ") << kAxes[a] << "'\nplot ";
        bool first = true;
        for (std::size_t i = 0; i < jobs.size(); ++i) {
          const std::string& name = jobs[i]->subject.name;
          // Its curve lies on afitsmc's wherever the layer does not act (docs/results.md).
          if (name == "afitsmc-no-port-layer") continue;
          gp << (first ? "" : ", ") << "'" << dir << "/bode-" << scenario << "-" << name
             << ".dat' using 1:" << 2 + 2 * a + row << " with linespoints pt 7 ps 0.5 lw "
             << (name == "afitsmc" || name == "unpowered" ? 3 : 1)
             << (name == "unpowered" ? " lc rgb 'grey40' dt 2" : "") << " title '" << name << "'";
          first = false;
        }
        gp << "\n";
      }
      gp << "unset yrange\n";
    }
    gp << "unset multiplot\n";
  }
  return std::system(("gnuplot '" + script + "'").c_str()) == 0;
}

}  // namespace

std::vector<TransparencySubject> PaperFeelSubjects() {
  std::vector<TransparencySubject> subjects;
  for (const auto kind : control::kAllControllers) {
    subjects.push_back(ParseSubject(control::ControllerName(kind)));
  }
  // What the passivity layer (FeedforwardParams::port, on in afitsmc's defaults) costs in felt
  // mass: the same law with it off.
  TransparencySubject off = ParseSubject("afitsmc");
  off.params.sliding.port.enabled = false;
  off.name = "afitsmc-no-port-layer";
  subjects.push_back(off);
  subjects.push_back(ParseSubject("unpowered"));
  return subjects;
}

std::string RunPaperFeel(const std::vector<Scenario>& scenarios, const std::string& out_dir,
                         int threads, bool plots) {
  return RunPaperFeel(scenarios, PaperFeelSubjects(), out_dir, threads, plots);
}

std::string RunPaperFeel(const std::vector<Scenario>& scenarios,
                         const std::vector<TransparencySubject>& subjects,
                         const std::string& out_dir, int threads, bool plots) {
  if (std::none_of(subjects.begin(), subjects.end(), [](const TransparencySubject& s) {
        return s.kind == TransparencySubject::Kind::kUnpowered;
      })) {
    throw std::invalid_argument("RunPaperFeel: the subjects need the unpowered device");
  }
  const auto start = std::chrono::steady_clock::now();
  const TransparencyOptions options = QuickFeelOptions();
  std::vector<FeelJob> jobs;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    for (const TransparencySubject& subject : subjects) jobs.push_back({s, subject, {}, {}});
  }
  Parallel(jobs.size(), threads, [&](std::size_t i) {
    FeelJob& job = jobs[i];
    job.result = MeasureTransparency(scenarios[job.scenario], job.subject, options);
    if (job.result.faulted) {
      // As the paper's runs: the paper's gains need the study's limits (StudyDevice()); the trip
      // with the device's is kept in the name.
      TransparencyOptions study = options;
      study.device = StudyDevice();
      const std::string trip = job.result.fault;
      job.result = MeasureTransparency(scenarios[job.scenario], job.subject, study);
      job.study_limits_after = trip;
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::ordered_json j;
  j["excitation"] = {{"kind", "multisine"},
                     {"f_low_hz", options.f_low_hz},
                     {"f_high_hz", options.f_high_hz},
                     {"line_amplitude_n", options.amplitude_n},
                     {"period_s", options.period_s},
                     {"periods", options.periods},
                     {"settle_s", options.settle_s},
                     {"seed", options.seed},
                     {"fit_band_hz", {options.fit_low_hz, options.fit_high_hz}},
                     {"at_1hz", "|Z(1 Hz)| / (2 pi 1 Hz), diagonal of the 3x3 Z"}};
  j["limits"] = "device; per entry, study after a trip";
  j["seconds"] = seconds;
  std::ostringstream md;
  md << "## What the wearer feels: apparent mass at each scenario's pose\n\n"
     << "The transparency benchmark's multisine (docs/results.md, \"What the wearer feels\"), "
        "cheap form: "
     << options.amplitude_n << " N a line over " << options.f_low_hz << "-" << options.f_high_hz
     << " Hz, " << options.periods << " period of " << options.period_s << " s after "
     << options.settle_s
     << " s, one amplitude, no breakaway; default gains, the device's limits (a controller that "
        "trips with them is measured again with the study's, as the paper's runs are). Fitted: the "
        "mass of "
        "Z = m jw + b + k / (jw) over 0.5-5 Hz; at 1 Hz: |Z(1 Hz)| / w. % unpowered: the mass at "
        "1 Hz over the unpowered device's. afitsmc-no-port-layer: afitsmc with its passivity "
        "layer off. "
     << jobs.size() << " measurements took " << Short(seconds) << " s wall.\n\n";
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    const std::string& name = scenarios[s].name;
    std::vector<const FeelJob*> of;
    const FeelJob* unpowered = nullptr;
    for (const FeelJob& job : jobs) {
      if (job.scenario != s) continue;
      of.push_back(&job);
      if (job.subject.kind == TransparencySubject::Kind::kUnpowered) unpowered = &job;
    }
    const ApparentMass reference = ApparentMassOf(unpowered->result);
    md << "### " << name
       << "\n\n| controller | fitted x [kg] | fitted y | fitted z | at 1 Hz x [kg] "
       << "| at 1 Hz y | at 1 Hz z | % unpowered x | % y | % z |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const FeelJob* job : of) {
      const ApparentMass m = ApparentMassOf(job->result);
      nlohmann::ordered_json entry = nlohmann::ordered_json::parse(ApparentMassJson(m));
      entry["seconds"] = m.seconds;
      entry["limits"] = job->study_limits_after.empty() ? "device" : "study";
      if (!job->study_limits_after.empty()) entry["device_trip"] = job->study_limits_after;
      j["scenarios"][name][job->subject.name] = entry;
      md << "| " << job->subject.name
         << (job->study_limits_after.empty()
                 ? std::string()
                 : " (study limits; " + job->study_limits_after + " with the device's)")
         << (m.faulted ? " (tripped: " + m.fault + ")" : "");
      for (int a = 0; a < 3; ++a) md << " | " << Short(m.fitted_kg[a]);
      for (int a = 0; a < 3; ++a) md << " | " << Short(m.at_1hz_kg[a]);
      for (int a = 0; a < 3; ++a) {
        md << " | " << Short(100 * m.at_1hz_kg[a] / reference.at_1hz_kg[a]) << " %";
      }
      md << " |\n";
    }
    const bool drawn = WriteScenarioBode(out_dir, name, of, plots);
    md << "\nBode plot: bode-" << name << (drawn ? ".png" : ".dat files (no gnuplot)") << ".\n\n";
  }
  OpenOut(out_dir + "/apparent_mass.json") << j.dump(2) << "\n";
  std::printf("paper: apparent mass of %zu subjects on %zu scenarios, %.1f s\n", subjects.size(),
              scenarios.size(), seconds);
  return md.str();
}

void AppendApparentMassSection(const std::string& summary_path,
                               const std::vector<std::string>& case_lines) {
  using nlohmann::json;
  std::vector<json> cases;
  for (const std::string& line : case_lines) cases.push_back(json::parse(line));
  if (cases.empty() || !cases[0].contains("unpowered_apparent_mass")) return;
  std::vector<std::string> names;
  for (const json& run : cases[0]["runs"]) names.push_back(run["controller"]);
  names.push_back("unpowered");
  const auto mass_of = [&](const json& c, std::size_t k) -> const json& {
    return k + 1 < names.size() ? c["runs"][k]["apparent_mass"] : c["unpowered_apparent_mass"];
  };
  const auto number = [](const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  std::ofstream md(summary_path, std::ios::app);
  md << "\n## Apparent mass at the cuff\n\n"
     << "Each case at its start pose, the transparency benchmark's multisine in its cheap form "
        "(sweep key apparent_mass; docs/results.md, \"What the wearer feels: every controller\"): "
        "the mass at 1 Hz (|Z(1 Hz)| / w) and the fitted one (0.5-5 Hz) per axis, median / p95 "
        "over the cases that did not trip; % unpowered: the case's mass at 1 Hz over the same "
        "case's unpowered device, median / p95.\n\n"
     << "| controller | measured | at 1 Hz x [kg] | at 1 Hz y | at 1 Hz z | fitted x [kg] | "
        "fitted y | fitted z | % unpowered x | % y | % z |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto stat = [](std::vector<double> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
    std::sort(v.begin(), v.end());
    return Short(Quantile(v, 0.5)) + " / " + Short(Quantile(v, 0.95));
  };
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::array<std::vector<double>, 3> at1, fitted, ratio;
    std::size_t measured = 0;
    for (const json& c : cases) {
      const json& m = mass_of(c, k);
      const json& u = mass_of(c, names.size() - 1);
      if (m.contains("fault")) continue;
      ++measured;
      for (int a = 0; a < 3; ++a) {
        at1[a].push_back(number(m["at_1hz_kg"][a]));
        fitted[a].push_back(number(m["fitted_kg"][a]));
        if (!u.contains("fault")) {
          ratio[a].push_back(100 * number(m["at_1hz_kg"][a]) / number(u["at_1hz_kg"][a]));
        }
      }
    }
    md << "| " << names[k] << " | " << measured << " of " << cases.size();
    for (int a = 0; a < 3; ++a) md << " | " << stat(at1[a]);
    for (int a = 0; a < 3; ++a) md << " | " << stat(fitted[a]);
    for (int a = 0; a < 3; ++a) md << " | " << stat(ratio[a]) << " %";
    md << " |\n";
  }
}

}  // namespace exo::study
