// SPDX-License-Identifier: MIT
#include "report.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace exo::study {
namespace {

std::ofstream Open(const std::string& path) {
  std::ofstream out(path);
  if (!out) {
    throw std::runtime_error("cannot write " + path);
  }
  return out;
}

template <typename V>
void Columns(std::ofstream& out, const V& v) {
  char buffer[32];
  for (int i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, ",%.9g", v[i]);
    out << buffer;
  }
}

}  // namespace

void WriteTimeSeries(const std::string& path, const std::vector<Sample>& samples) {
  // Samples are written as kept (RunOptions::sample_every).
  std::ofstream out = Open(path);
  out << "t";
  for (const char* name : {"q", "qd", "tau", "e"}) {
    for (int j = 1; j <= 5; ++j) out << "," << name << j;
  }
  out << ",fc_x,fc_y,fc_z";
  for (const char* name : {"s", "k1_", "k2_"}) {
    for (int j = 1; j <= 5; ++j) out << "," << name << j;
  }
  out << "\n";
  char buffer[32];
  for (const Sample& s : samples) {
    std::snprintf(buffer, sizeof buffer, "%.6f", s.t_s);
    out << buffer;
    Columns(out, s.q);
    Columns(out, s.qd);
    Columns(out, s.torque);
    Columns(out, s.error);
    Columns(out, s.cuff_force);
    Columns(out, s.surface);
    Columns(out, s.gain1);
    Columns(out, s.gain2);
    out << "\n";
  }
}

namespace {

void WriteWindows(std::ostream& out, const char* name, const std::vector<WindowMetrics>& windows) {
  out << "  \"" << name << "\": [";
  char buffer[512];
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const WindowMetrics& w = windows[i];
    std::snprintf(
        buffer, sizeof buffer,
        "%s\n    {\"t0\": %.6g, \"t1\": %.6g, \"ise\": %.9g, \"chatter\": %.9g, "
        "\"vibration_nm\": %.9g, \"peak_force\": %.9g, \"k1_max\": %.9g, \"k2_max\": %.9g}",
        i > 0 ? "," : "", w.t0_s, w.t1_s, w.ise, w.chatter, w.vibration_nm, w.peak_force, w.k1_max,
        w.k2_max);
    out << buffer;
  }
  out << (windows.empty() ? "]" : "\n  ]");
}

}  // namespace

void WriteMetricsJson(const std::string& path, const std::string& scenario,
                      const std::string& controller, const RunResult& r) {
  std::ofstream out = Open(path);
  char buffer[1024];
  std::snprintf(
      buffer, sizeof buffer,
      "{\n  \"scenario\": \"%s\",\n  \"controller\": \"%s\",\n  \"ise\": %.9g,\n  \"itse\": %.9g,\n"
      "  \"ce\": %.9g,\n  \"acm\": %.9g,\n  \"chatter\": %.9g,\n  \"rms_force\": %.9g,\n"
      "  \"peak_force\": %.9g,\n  \"vibration_nm\": %.9g,\n  \"ticks\": %u,\n  "
      "\"incomplete_ticks\": %u,\n"
      "  \"ticks_over_budget\": %u,\n  \"max_bus_bits_per_tick\": %d,\n  \"finite\": %s,\n"
      "  \"limits\": \"%s\",\n  \"fault\": \"%s\",\n  \"fault_tick\": %s,\n"
      "  \"max_command_nm\": %.9g,\n  \"max_command_step_nm\": %.9g,\n",
      scenario.c_str(), controller.c_str(), r.metrics.ise, r.metrics.itse, r.metrics.ce,
      r.metrics.acm, r.metrics.chatter, r.metrics.rms_force, r.metrics.peak_force,
      r.metrics.vibration_nm, r.ticks, r.incomplete_ticks, r.ticks_over_budget, r.max_bus_bits,
      r.finite ? "true" : "false", r.study_limits ? "study" : "device",
      app::FaultCauseName(r.fault_cause),
      r.fault_tick >= 0 ? std::to_string(r.fault_tick).c_str() : "null", r.max_command_nm,
      r.max_command_step_nm);
  out << buffer;
  if (r.k1_limit > 0) {
    std::snprintf(buffer, sizeof buffer,
                  "  \"gain_limits\": {\"k1_max\": %.9g, \"k2_max\": %.9g},\n", r.k1_limit,
                  r.k2_limit);
    out << buffer;
  }
  if (r.port_layer) {
    // The passivity layer: the port tank's lowest level and where the layer scaled the law.
    std::snprintf(
        buffer, sizeof buffer,
        "  \"port_energy_j\": {\"min\": %.9g, \"acted_ticks\": %u, \"first_acted_s\": "
        "%s},\n",
        r.port_energy_min_j, r.port_acted_ticks,
        r.port_first_acted_s >= 0 ? std::to_string(r.port_first_acted_s).c_str() : "null");
    out << buffer;
  }
  if (r.metrics.release_feedback_nm >= 0) {
    std::snprintf(buffer, sizeof buffer, "  \"release_feedback_nm\": %.9g,\n",
                  r.metrics.release_feedback_nm);
    out << buffer;
  }
  if (!r.metrics.blocks.empty()) {
    WriteWindows(out, "blocks", r.metrics.blocks);
    out << ",\n";
  }
  WriteWindows(out, "windows", r.metrics.windows);
  out << "\n}\n";
}

bool WritePlots(const std::string& dir, const std::string& title) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return false;
  }
  // Columns of timeseries.csv: t 1, q 2-6, qd 7-11, tau 12-16, e 17-21, fc 22-24, s 25-29,
  // k1 30-34, k2 35-39.
  const std::string script = dir + "/plots.gp";
  {
    std::ofstream gp = Open(script);
    gp << "set datafile separator ','\nset terminal pngcairo size 1000,600 noenhanced\n"
       << "set key outside right\nset grid\nset xlabel 't [s]'\n"
       << "set output '" << dir << "/force.png'\nset title '" << title
       << ": cuff force f_c (truth)'\n"
       << "set ylabel 'N'\nplot '" << dir
       << "/timeseries.csv' every ::1 using 1:22 with lines title 'fc_x', "
       << "'' every ::1 using 1:23 with lines title 'fc_y', '' every ::1 using 1:24 with lines "
          "title 'fc_z'\n"
       << "set output '" << dir << "/torque.png'\nset title '" << title
       << ": joint torques'\nset ylabel 'N m'\n"
       << "plot for [j=1:5] '" << dir
       << "/timeseries.csv' every ::1 using 1:(column(11+j)) with lines title sprintf('tau%d', j)\n"
       << "set output '" << dir << "/surface.png'\nset title '" << title
       << ": sliding variables'\nset ylabel 's'\n"
       << "plot for [j=1:5] '" << dir
       << "/timeseries.csv' every ::1 using 1:(column(24+j)) with lines title sprintf('s%d', j)\n";
  }
  return std::system(("gnuplot '" + script + "'").c_str()) == 0;
}

}  // namespace exo::study
