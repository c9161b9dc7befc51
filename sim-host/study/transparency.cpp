// SPDX-License-Identifier: MIT
#include "transparency.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "exo/model/dynamics.hpp"

namespace exo::study {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double Multisine::Value(double t_s) const {
  double sum = 0;
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    sum += amplitude_n * std::sin(2 * kPi * FrequencyHz(i) * t_s + phase_rad[i]);
  }
  return sum;
}

double Multisine::Peak() const {
  double peak = 0;
  for (int k = 0; k < 5000; ++k) {
    peak = std::max(peak, std::abs(Value(period_s * k / 5000.0)));
  }
  return peak;
}

Multisine MakeMultisine(double f_low_hz, double f_high_hz, int lines, double period_s,
                        double amplitude_n, std::uint64_t seed) {
  if (!(f_low_hz > 0 && f_high_hz > f_low_hz && lines >= 2 && period_s > 0)) {
    throw std::invalid_argument("MakeMultisine: needs 0 < f_low < f_high, lines >= 2, period > 0");
  }
  Multisine m;
  m.period_s = period_s;
  m.amplitude_n = amplitude_n;
  for (int i = 0; i < lines; ++i) {
    const double f = f_low_hz * std::pow(f_high_hz / f_low_hz, i / (lines - 1.0));
    const int h = std::max(1, static_cast<int>(std::lround(f * period_s)));
    if (m.harmonics.empty() || h > m.harmonics.back()) {
      m.harmonics.push_back(h);
    }
  }
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
  for (std::size_t i = 0; i < m.harmonics.size(); ++i) {
    m.phase_rad.push_back(phase(random));
  }
  return m;
}

std::vector<Complex> LineSpectrum(const std::vector<double>& x, std::size_t first, std::size_t n,
                                  const std::vector<int>& harmonics) {
  std::vector<Complex> out;
  out.reserve(harmonics.size());
  for (const int h : harmonics) {
    Complex sum = 0;
    const double step = -2 * kPi * h / static_cast<double>(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double angle = step * static_cast<double>(k % n);
      sum += x[first + k] * Complex(std::cos(angle), std::sin(angle));
    }
    out.push_back(sum);
  }
  return out;
}

LineEstimate H1(const std::vector<Complex>& x, const std::vector<Complex>& y) {
  Complex cross = 0;
  double xx = 0, yy = 0;
  for (std::size_t p = 0; p < x.size() && p < y.size(); ++p) {
    cross += std::conj(x[p]) * y[p];
    xx += std::norm(x[p]);
    yy += std::norm(y[p]);
  }
  LineEstimate e;
  e.h = xx > 0 ? cross / xx : Complex(0);
  e.coherence = xx > 0 && yy > 0 ? std::norm(cross) / (xx * yy) : 0;
  return e;
}

ImpedanceFit FitMassDamperSpring(const std::vector<double>& f_hz, const std::vector<Complex>& z,
                                 double f_low_hz, double f_high_hz) {
  // Normal equations of Im Z = m w - k / w: [sum w^2, -n; -n, sum 1/w^2] [m; k] = [sum w Im;
  // -sum Im / w].
  double sww = 0, siw = 0, swi = 0, sim = 0, re = 0;
  int n = 0;
  for (std::size_t i = 0; i < f_hz.size(); ++i) {
    if (f_hz[i] < f_low_hz - 1e-9 || f_hz[i] > f_high_hz + 1e-9) continue;
    const double w = 2 * kPi * f_hz[i];
    sww += w * w;
    siw += 1 / (w * w);
    swi += w * z[i].imag();
    sim += z[i].imag() / w;
    re += z[i].real();
    ++n;
  }
  ImpedanceFit fit;
  fit.points = n;
  if (n < 2) return fit;
  const double det = sww * siw - static_cast<double>(n) * n;
  fit.mass_kg = (swi * siw - n * sim) / det;
  fit.stiffness_nm = (n * swi - sww * sim) / det;
  fit.damping_nsm = re / n;
  return fit;
}

Eigen::Matrix<Complex, 3, 3> ImpedanceMatrix(const std::vector<std::vector<Spectrum3>>& f,
                                             const std::vector<std::vector<Spectrum3>>& v) {
  Eigen::Matrix<Complex, 3, 3> fv = Eigen::Matrix<Complex, 3, 3>::Zero();
  Eigen::Matrix<Complex, 3, 3> vv = Eigen::Matrix<Complex, 3, 3>::Zero();
  for (std::size_t e = 0; e < f.size(); ++e) {
    for (std::size_t p = 0; p < f[e].size(); ++p) {
      fv += f[e][p] * v[e][p].adjoint();
      vv += v[e][p] * v[e][p].adjoint();
    }
  }
  return fv * vv.inverse();
}

Eigen::Matrix3d CartesianMass(const plant::PlantParams<5>& plant,
                              const Eigen::Matrix<double, 5, 1>& q) {
  const auto kin = model::ComputeKinematics(plant.chain, q);
  Eigen::Matrix<double, 5, 5> mass =
      model::MassMatrix(kin, model::ComputeComposites(plant.chain, kin));
  mass.diagonal() += plant.armature_kgm2;
  const Eigen::Matrix<double, 3, 5> j = model::ToolJacobian(kin);
  return (j * mass.inverse() * j.transpose()).inverse();
}

TransparencySubject ParseSubject(const std::string& name) {
  TransparencySubject s;
  s.name = name;
  if (name == "unpowered") {
    s.kind = TransparencySubject::Kind::kUnpowered;
  } else if (name == "host-gravity") {
    s.kind = TransparencySubject::Kind::kHostGravity;
  } else if (!control::ParseControllerName(name.c_str(), &s.controller)) {
    throw std::invalid_argument("unknown controller '" + name +
                                "' (a firmware controller, unpowered or host-gravity)");
  }
  return s;
}

RunResult RunPush(const Scenario& base, control::ControllerKind controller,
                  const std::vector<ForceTerm>& terms, double duration_s,
                  const app::DeviceDescription& device,
                  const control::ControllerParams<double, 5>& params) {
  Scenario s = base;
  s.qd0.setZero();
  s.force = terms;
  s.force_period_s = 0;
  s.duration_s = duration_s;
  s.faults = plant::FaultPlan{};
  RunOptions run;
  run.controller = controller;
  run.params = params;
  run.device = device;
  run.end_at_fault = true;
  return RunInProcess(s, run);
}

namespace {

// One record: the truth cuff force and velocity, base frame, every tick.
struct Record {
  std::vector<Eigen::Vector3d> force, velocity, position;
  bool faulted = false;
  std::string fault;
};

using ForceFunction = std::function<Eigen::Vector3d(double)>;

// A host law on the truth plant (unpowered or host-gravity), 1 kHz, torque held over the tick.
Record RunHost(const Scenario& scenario, const TransparencySubject& subject,
               const ForceFunction& push, double duration_s) {
  plant::PlantParams<5> params = MakePlantParams(scenario);
  if (subject.kind == TransparencySubject::Kind::kUnpowered) {
    params.chain.gravity.setZero();  // held about its pose without its sag (docs/results.md)
  }
  plant::Plant<5> plant(params);
  plant.Reset(scenario.q0, Eigen::Matrix<double, 5, 1>::Zero());
  const double dt = 1e-3;
  const double alpha = 1 - std::exp(-2 * kPi * 20.0 * dt);  // the firmware's q''^ filter, 20 Hz
  Eigen::Vector3d previous_v = Eigen::Vector3d::Zero(), acceleration = Eigen::Vector3d::Zero();
  Record r;
  const auto ticks = static_cast<long>(std::llround(duration_s / dt));
  const plant::Plant<5>::VoluntaryForce human = push;
  for (long k = 0; k < ticks; ++k) {
    const auto kin = model::ComputeKinematics(params.chain, plant.state().q);
    const Eigen::Matrix<double, 3, 5> j = model::ToolJacobian(kin);
    const Eigen::Vector3d v = j * plant.state().qd;
    Eigen::Matrix<double, 5, 1> torque = Eigen::Matrix<double, 5, 1>::Zero();
    if (subject.kind == TransparencySubject::Kind::kHostGravity) {
      if (k > 0) acceleration += alpha * ((v - previous_v) / dt - acceleration);
      torque = model::Gravity(params.chain, kin, model::ComputeComposites(params.chain, kin)) -
               j.transpose() * (subject.extra_mass_kg * acceleration);
    }
    previous_v = v;
    plant.Advance(torque, human, dt, 10);
    const auto after = model::ComputeKinematics(params.chain, plant.state().q);
    r.force.push_back(plant.CuffForce());
    r.velocity.push_back(model::ToolJacobian(after) * plant.state().qd);
    r.position.push_back(after.tool);
  }
  return r;
}

Record RunFirmware(const Scenario& base, const TransparencySubject& subject,
                   const std::vector<ForceTerm>& terms, double duration_s,
                   const TransparencyOptions& options) {
  const RunResult result =
      RunPush(base, subject.controller, terms, duration_s, options.device, subject.params);
  const plant::PlantParams<5> params = MakePlantParams(base);
  Record r;
  for (const Sample& sample : result.samples) {
    const auto kin = model::ComputeKinematics(params.chain, sample.q);
    r.force.push_back(sample.cuff_force);
    r.velocity.push_back(model::ToolJacobian(kin) * sample.qd);
    r.position.push_back(kin.tool);
  }
  if (result.fault_tick >= 0 || !result.finite) {
    r.faulted = true;
    r.fault = result.fault_tick >= 0 ? app::FaultCauseName(result.fault_cause) : "not finite";
  }
  return r;
}

Record RunTerms(const Scenario& scenario, const TransparencySubject& subject,
                const std::vector<ForceTerm>& terms, double duration_s,
                const TransparencyOptions& options) {
  if (subject.kind == TransparencySubject::Kind::kFirmware) {
    return RunFirmware(scenario, subject, terms, duration_s, options);
  }
  Scenario s = scenario;
  s.force = terms;
  s.force_period_s = 0;
  return RunHost(
      scenario, subject, [&s](double t) { return s.VoluntaryForce(t); }, duration_s);
}

std::vector<ForceTerm> MultisineTerms(const Multisine& m, int axis) {
  std::vector<ForceTerm> terms;
  for (std::size_t i = 0; i < m.harmonics.size(); ++i) {
    ForceTerm t;
    t.kind = ForceTerm::Kind::kSin;
    t.axis = axis;
    t.amplitude_n = m.amplitude_n;
    t.frequency_rad_s = 2 * kPi * m.FrequencyHz(i);
    t.phase_rad = m.phase_rad[i];
    terms.push_back(t);
  }
  return terms;
}

// Per line: spectra[line][experiment][period].
struct Spectra {
  std::vector<std::vector<std::vector<Spectrum3>>> f, v;
  bool faulted = false;
  std::string fault;
};

Spectra MeasureSpectra(const Scenario& scenario, const TransparencySubject& subject,
                       const Multisine& m, const TransparencyOptions& options) {
  const double dt = 1e-3;
  const auto n = static_cast<std::size_t>(std::llround(m.period_s / dt));
  const auto settle = static_cast<std::size_t>(std::llround(options.settle_s / dt));
  const std::size_t lines = m.harmonics.size();
  Spectra out;
  out.f.assign(lines, std::vector<std::vector<Spectrum3>>(3));
  out.v = out.f;
  for (int axis = 0; axis < 3; ++axis) {
    const Record r = RunTerms(scenario, subject, MultisineTerms(m, axis),
                              options.settle_s + options.periods * m.period_s, options);
    if (r.faulted || r.force.size() < settle + options.periods * n) {
      out.faulted = true;
      out.fault = r.faulted ? r.fault : "short record";
      return out;
    }
    for (int c = 0; c < 3; ++c) {
      std::vector<double> fc(r.force.size()), vc(r.force.size());
      for (std::size_t k = 0; k < r.force.size(); ++k) {
        fc[k] = r.force[k][c];
        vc[k] = r.velocity[k][c];
      }
      for (int p = 0; p < options.periods; ++p) {
        const std::size_t first = settle + p * n;
        const auto fs = LineSpectrum(fc, first, n, m.harmonics);
        const auto vs = LineSpectrum(vc, first, n, m.harmonics);
        for (std::size_t l = 0; l < lines; ++l) {
          if (c == 0) {
            out.f[l][axis].push_back(Spectrum3::Zero());
            out.v[l][axis].push_back(Spectrum3::Zero());
          }
          out.f[l][axis][p][c] = fs[l];
          out.v[l][axis][p][c] = vs[l];
        }
      }
    }
  }
  return out;
}

double Breakaway(const Scenario& scenario, const TransparencySubject& subject, int axis,
                 const TransparencyOptions& options, bool* faulted) {
  // A ramp of the hand's force as a slow sine (the scenario format's terms): amplitude A sin(w t)
  // with w = 0.05 rad/s is within 2 % of the ramp A w t over the 10 s it runs.
  const double w = 0.05, start = 1.0;
  ForceTerm t;
  t.kind = ForceTerm::Kind::kSin;
  t.axis = axis;
  t.amplitude_n = options.breakaway_rate_n_s / w;
  t.frequency_rad_s = w;
  t.phase_rad = -w * start;
  t.start_s = start;
  const Record r = RunTerms(scenario, subject, {t}, start + options.breakaway_max_s, options);
  *faulted = *faulted || r.faulted;
  const auto first = static_cast<std::size_t>(start / 1e-3);
  if (r.position.size() <= first) return -1;
  const double x0 = r.position[first - 1][axis];
  for (std::size_t k = first; k < r.position.size(); ++k) {
    if (std::abs(r.position[k][axis] - x0) >= options.breakaway_mm * 1e-3) {
      return std::abs(r.force[k][axis]);
    }
  }
  return -1;
}

void FillAxes(const Multisine& m, const Spectra& s, const TransparencyOptions& options,
              TransparencyResult* out) {
  for (int a = 0; a < 3; ++a) {
    AxisTransparency& axis = out->axes[a];
    std::vector<Complex> siso;
    for (std::size_t l = 0; l < m.harmonics.size(); ++l) {
      const Eigen::Matrix<Complex, 3, 3> z = ImpedanceMatrix(s.f[l], s.v[l]);
      std::vector<Complex> vp, fp;
      for (const auto& p : s.v[l][a]) vp.push_back(p[a]);
      for (const auto& p : s.f[l][a]) fp.push_back(p[a]);
      const LineEstimate h = H1(vp, fp);
      axis.f_hz.push_back(m.FrequencyHz(l));
      axis.z.push_back(z(a, a));
      axis.magnitude.push_back(std::abs(z(a, a)));
      axis.phase_deg.push_back(std::arg(z(a, a)) * 180 / kPi);
      axis.coherence.push_back(h.coherence);
      siso.push_back(h.h);
    }
    const ImpedanceFit fit =
        FitMassDamperSpring(axis.f_hz, axis.z, options.fit_low_hz, options.fit_high_hz);
    axis.apparent_mass_kg = fit.mass_kg;
    axis.damping_nsm = fit.damping_nsm;
    axis.stiffness_nm = fit.stiffness_nm;
    axis.siso_mass_kg =
        FitMassDamperSpring(axis.f_hz, siso, options.fit_low_hz, options.fit_high_hz).mass_kg;
    axis.coherence_min = 1;
    for (std::size_t l = 0; l < axis.f_hz.size(); ++l) {
      if (axis.f_hz[l] >= options.fit_low_hz - 1e-9 && axis.f_hz[l] <= options.fit_high_hz + 1e-9)
        axis.coherence_min = std::min(axis.coherence_min, axis.coherence[l]);
    }
  }
}

}  // namespace

TransparencyResult MeasureTransparency(const Scenario& scenario, const TransparencySubject& subject,
                                       const TransparencyOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  TransparencyResult out;
  out.subject = subject.name;
  out.scenario = scenario.name;
  out.model_mass = CartesianMass(MakePlantParams(scenario), scenario.q0);
  const Multisine m = MakeMultisine(options.f_low_hz, options.f_high_hz, options.lines,
                                    options.period_s, options.amplitude_n, options.seed);
  out.amplitude_n = m.amplitude_n;
  out.peak_n = m.Peak();
  const Spectra s = MeasureSpectra(scenario, subject, m, options);
  if (s.faulted) {
    out.faulted = true;
    out.fault = s.fault;
  } else {
    FillAxes(m, s, options, &out);
  }
  if (options.check_linearity && !out.faulted) {
    Multisine twice = m;
    twice.amplitude_n *= 2;
    const Spectra s2 = MeasureSpectra(scenario, subject, twice, options);
    TransparencyResult r2;
    if (!s2.faulted) FillAxes(twice, s2, options, &r2);
    for (int a = 0; a < 3; ++a) {
      out.axes[a].mass_2x_kg = r2.axes[a].apparent_mass_kg;
      out.axes[a].damping_2x_nsm = r2.axes[a].damping_nsm;
      const auto close = [&](double x, double y) {
        return std::abs(x - y) <= options.linearity_tolerance * std::max(std::abs(x), std::abs(y));
      };
      out.linear = out.linear && !s2.faulted &&
                   close(out.axes[a].apparent_mass_kg, r2.axes[a].apparent_mass_kg) &&
                   close(out.axes[a].damping_nsm, r2.axes[a].damping_nsm);
    }
  }
  if (options.breakaway) {
    for (int a = 0; a < 3; ++a) {
      bool faulted = false;
      out.axes[a].breakaway_n = Breakaway(scenario, subject, a, options, &faulted);
      if (faulted && !out.faulted) {
        out.fault = "breakaway run tripped";
      }
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

namespace {
std::ofstream OpenOut(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}
const char* const kAxisNames[3] = {"x", "y", "z"};
}  // namespace

void WriteTransparencyJson(const std::string& path, const TransparencyResult& r,
                           const TransparencyOptions& o) {
  nlohmann::ordered_json j;
  j["controller"] = r.subject;
  j["scenario"] = r.scenario;
  j["excitation"] = {{"kind", "multisine"},
                     {"f_low_hz", o.f_low_hz},
                     {"f_high_hz", o.f_high_hz},
                     {"line_amplitude_n", r.amplitude_n},
                     {"peak_n", r.peak_n},
                     {"period_s", o.period_s},
                     {"periods", o.periods},
                     {"settle_s", o.settle_s},
                     {"seed", o.seed},
                     {"fit_band_hz", {o.fit_low_hz, o.fit_high_hz}},
                     {"estimator", "H1, 3x3 over the three axis experiments; diagonal reported"}};
  j["linear"] = r.linear;
  j["linearity_tolerance"] = o.linearity_tolerance;
  if (r.faulted || !r.fault.empty()) j["fault"] = r.fault;
  j["seconds"] = r.seconds;
  for (int a = 0; a < 3; ++a) {
    const AxisTransparency& x = r.axes[a];
    nlohmann::ordered_json axis;
    axis["apparent_mass_kg"] = x.apparent_mass_kg;
    axis["damping_nsm"] = x.damping_nsm;
    axis["stiffness_nm"] = x.stiffness_nm;
    axis["breakaway_n"] = x.breakaway_n >= 0 ? nlohmann::ordered_json(x.breakaway_n)
                                             : nlohmann::ordered_json(nullptr);
    axis["coherence_min"] = x.coherence_min;
    axis["apparent_mass_2x_kg"] = x.mass_2x_kg;
    axis["damping_2x_nsm"] = x.damping_2x_nsm;
    axis["siso_mass_kg"] = x.siso_mass_kg;
    axis["model_mass_kg"] = r.model_mass(a, a);
    axis["f_hz"] = x.f_hz;
    axis["magnitude"] = x.magnitude;
    axis["phase_deg"] = x.phase_deg;
    axis["coherence"] = x.coherence;
    j["axes"][kAxisNames[a]] = axis;
  }
  OpenOut(path) << j.dump(2) << "\n";
}

void WriteTransparencyTable(const std::string& path, const std::vector<TransparencyResult>& rows) {
  std::ofstream out = OpenOut(path);
  out << "| controller | axis | apparent mass [kg] | model mass [kg] | damping [N s/m] | "
         "stiffness [N/m] | breakaway [N] | coherence min | |Z| at 1 Hz [N s/m] |\n"
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  char line[512];
  for (const TransparencyResult& r : rows) {
    for (int a = 0; a < 3; ++a) {
      const AxisTransparency& x = r.axes[a];
      double at1 = 0;
      for (std::size_t l = 0; l < x.f_hz.size(); ++l) {
        if (std::abs(x.f_hz[l] - 1.0) < 1e-6) at1 = x.magnitude[l];
      }
      char breakaway[32];
      if (x.breakaway_n >= 0) {
        std::snprintf(breakaway, sizeof breakaway, "%.3g", x.breakaway_n);
      } else {
        std::snprintf(breakaway, sizeof breakaway, "not reached");
      }
      std::snprintf(
          line, sizeof line, "| %s%s | %s | %.3g | %.3g | %.3g | %.3g | %s | %.3f | %.3g |\n",
          r.subject.c_str(), r.faulted ? " (tripped)" : "", kAxisNames[a], x.apparent_mass_kg,
          r.model_mass(a, a), x.damping_nsm, x.stiffness_nm, breakaway, x.coherence_min, at1);
      out << line;
    }
  }
}

bool WriteBodePlots(const std::string& dir, const std::vector<TransparencyResult>& results) {
  for (const TransparencyResult& r : results) {
    std::ofstream data = OpenOut(dir + "/bode-" + r.subject + ".dat");
    data << "# f_hz |Z|x phase_x |Z|y phase_y |Z|z phase_z\n";
    for (std::size_t l = 0; l < r.axes[0].f_hz.size(); ++l) {
      data << r.axes[0].f_hz[l];
      for (int a = 0; a < 3; ++a) {
        data << ' ' << r.axes[a].magnitude[l] << ' ' << r.axes[a].phase_deg[l];
      }
      data << '\n';
    }
  }
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return false;
  }
  const std::string script = dir + "/bode.gp";
  {
    std::ofstream gp = OpenOut(script);
    gp << "set terminal pngcairo size 1500,800 noenhanced\nset output '" << dir
       << "/bode.png'\nset multiplot layout 2,3\nset grid\nset logscale x\nset xlabel 'f [Hz]'\n";
    for (int row = 0; row < 2; ++row) {
      for (int a = 0; a < 3; ++a) {
        gp << (row == 0 ? "set logscale y\nset ylabel '|Z| [N s/m]'\n"
                        : "unset logscale y\nset ylabel 'phase [deg]'\n")
           << "set title '" << (row == 0 ? "|Z| " : "phase ") << kAxisNames[a] << "'\nplot ";
        for (std::size_t i = 0; i < results.size(); ++i) {
          gp << (i > 0 ? ", " : "") << "'" << dir << "/bode-" << results[i].subject
             << ".dat' using 1:" << 2 + 2 * a + row << " with linespoints title '"
             << results[i].subject << "'";
        }
        gp << "\n";
      }
    }
    gp << "unset multiplot\n";
  }
  return std::system(("gnuplot '" + script + "'").c_str()) == 0;
}

}  // namespace exo::study
