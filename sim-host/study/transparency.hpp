// SPDX-License-Identifier: MIT
// What the wearer feels (issue 32, docs/results.md "What the wearer feels: how it is measured"):
// the apparent impedance at the cuff, Z(jw) = F(jw) / v(jw), with F the force the human applies to
// the device through the cuff and v the cuff's velocity, both from the plant's truth.
//
// The estimator is a few pure functions: a periodic multisine on the record's frequency grid, the
// DFT of each period at the excited lines, the H1 estimate (cross spectrum over the input's auto
// spectrum, summed over periods) with its coherence, the 3x3 version over the three axis
// experiments (which removes what the hand and the cuff's other axes add), and the linear
// least-squares fit of Z = m jw + b + k / (jw). The orchestration (MeasureTransparency) runs them
// on the closed loop, once per axis and amplitude.
#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace exo::study {

using Complex = std::complex<double>;

// A sum of sines a sin(2 pi f_i t + phi_i), every f_i a whole number of cycles per period, so one
// period's DFT needs no window and a record of whole periods has no leakage.
struct Multisine {
  double period_s = 5;
  double amplitude_n = 0.1;       // of each line [N]
  std::vector<int> harmonics;     // f_i = harmonics[i] / period_s
  std::vector<double> phase_rad;  // random, from the seed
  double FrequencyHz(std::size_t i) const { return harmonics[i] / period_s; }
  double Value(double t_s) const;
  double Peak() const;  // max |Value| over one period, sampled [N]
};

// `lines` log-spaced frequencies over [f_low, f_high] rounded to the grid 1 / period_s (duplicates
// dropped, so there may be fewer), phases uniform in [0, 2 pi) from `seed`.
Multisine MakeMultisine(double f_low_hz, double f_high_hz, int lines, double period_s,
                        double amplitude_n, std::uint64_t seed);

// The DFT of x over samples [first, first + n) at harmonic h of that span: sum x[k] e^{-j 2 pi h k
// / n}. One complex value per requested harmonic.
std::vector<Complex> LineSpectrum(const std::vector<double>& x, std::size_t first, std::size_t n,
                                  const std::vector<int>& harmonics);

// H1 over P periods of input x (here v) and output y (here F) at one line:
// H = sum_p conj(X_p) Y_p / sum_p |X_p|^2, coherence |sum conj(X) Y|^2 / (sum |X|^2 sum |Y|^2).
struct LineEstimate {
  Complex h;
  double coherence = 0;
};
LineEstimate H1(const std::vector<Complex>& x_periods, const std::vector<Complex>& y_periods);

// The fit of Z(jw) = m jw + b + k / (jw) to points (f_i, Z_i) with f_low <= f_i <= f_high, linear
// least squares on the complex points: b is the mean of Re Z, and (m, k) solve the least squares
// on Im Z = m w - k / w (the real and imaginary parts decouple).
struct ImpedanceFit {
  double mass_kg = 0, damping_nsm = 0, stiffness_nm = 0;
  int points = 0;
};
ImpedanceFit FitMassDamperSpring(const std::vector<double>& f_hz, const std::vector<Complex>& z,
                                 double f_low_hz, double f_high_hz);

// The 3x3 impedance F = Z v at one line, from the three axis experiments (multi-input H1):
// Z = S_Fv S_vv^-1 with S_Fv = sum F v^H and S_vv = sum v v^H over experiments and periods.
// f[e][p], v[e][p]: the 3-vector spectra of experiment e, period p.
using Spectrum3 = Eigen::Matrix<Complex, 3, 1>;
Eigen::Matrix<Complex, 3, 3> ImpedanceMatrix(const std::vector<std::vector<Spectrum3>>& f,
                                             const std::vector<std::vector<Spectrum3>>& v);

// The Cartesian mass at the cuff, (J (M + A)^-1 J^T)^-1, of the plant's chain at q with the
// actuators' armature A [kg].
Eigen::Matrix3d CartesianMass(const plant::PlantParams<5>& plant,
                              const Eigen::Matrix<double, 5, 1>& q);

// What pushes the device. A firmware controller over the closed loop (RunInProcess), or a law on
// the truth plant directly: `unpowered` (zero torque, the plant's gravity off: the unpowered
// device about its pose without its sag; docs/results.md), or `host-gravity` (the truth gravity
// G(q) every tick, optionally with a Cartesian extra mass -J^T m_add a^, a^ the cuff acceleration
// from a filtered difference of J q' as the firmware estimates q'': a law known to add m_add).
struct TransparencySubject {
  enum class Kind : std::uint8_t { kFirmware, kUnpowered, kHostGravity } kind = Kind::kFirmware;
  control::ControllerKind controller = control::ControllerKind::kAfitsmc;
  double extra_mass_kg = 0;                       // kHostGravity only
  std::string name;                               // as reported
  control::ControllerParams<double, 5> params{};  // kFirmware only: the controller's gains
};
// "unpowered", "host-gravity" or a firmware controller name; throws std::invalid_argument.
TransparencySubject ParseSubject(const std::string& name);

// The scenario's pose at rest, the hand's force replaced by `terms`, no faults, for `duration_s`
// on the closed loop with `device`, ending at a trip: how a benchmark's push drives the device
// (the transparency runs here, the walls in walls.hpp).
RunResult RunPush(const Scenario& base, control::ControllerKind controller,
                  const std::vector<ForceTerm>& terms, double duration_s,
                  const app::DeviceDescription& device,
                  const control::ControllerParams<double, 5>& params = {});

struct TransparencyOptions {
  double f_low_hz = 0.2, f_high_hz = 20;
  int lines = 30;
  double period_s = 5;
  int periods = 3;  // averaged
  double settle_s = 2;
  double amplitude_n = 0.1;     // of each line [N]; the linearity check runs at twice this
  bool check_linearity = true;  // also at 2 x amplitude_n
  double fit_low_hz = 0.5, fit_high_hz = 5;
  double linearity_tolerance = 0.1;  // relative agreement of the fitted mass and damping
  bool breakaway = true;
  double breakaway_rate_n_s = 1;  // the slow push: a ramp of the hand's force [N/s]
  double breakaway_mm = 1;        // the displacement that counts as moved
  double breakaway_max_s = 10;    // the ramp gives up here (breakaway_n < 0: not reached)
  std::uint64_t seed = 32;
  app::DeviceDescription device{};
};

struct AxisTransparency {
  double apparent_mass_kg = 0, damping_nsm = 0, stiffness_nm = 0;
  double breakaway_n = -1;   // < 0: the cuff did not move 1 mm within the ramp
  double coherence_min = 0;  // over the lines in the fit band
  // The same fit at twice the amplitude (linearity check); NaN if not run.
  double mass_2x_kg = 0, damping_2x_nsm = 0;
  std::vector<double> f_hz, magnitude, phase_deg, coherence;  // diagonal of the 3x3 Z
  std::vector<Complex> z;
  // The plain per-axis estimate F_a / v_a in the axis's own experiment (what a 1-D rig measures,
  // with the hand's and the cuff's cross-coupling in it), fitted the same way.
  double siso_mass_kg = 0;
};

struct TransparencyResult {
  std::string subject, scenario;
  std::array<AxisTransparency, 3> axes;
  Eigen::Matrix3d model_mass = Eigen::Matrix3d::Zero();  // CartesianMass at the pose
  bool linear = true;    // every axis's 2x fit within linearity_tolerance
  bool faulted = false;  // a firmware run tripped
  std::string fault;     // its cause
  double seconds = 0;    // wall time
  double amplitude_n = 0, peak_n = 0;
};

TransparencyResult MeasureTransparency(const Scenario& scenario, const TransparencySubject& subject,
                                       const TransparencyOptions& options);

// transparency.json, transparency.md; Bode plots (bode.png) with gnuplot if present, the result
// against the references given (unpowered, gravity). Returns whether the plots were drawn.
void WriteTransparencyJson(const std::string& path, const TransparencyResult& r,
                           const TransparencyOptions& options);
void WriteTransparencyTable(const std::string& path, const std::vector<TransparencyResult>& rows);
bool WriteBodePlots(const std::string& dir, const std::vector<TransparencyResult>& results);

}  // namespace exo::study
