// SPDX-License-Identifier: MIT
// The transparency estimator (sim-host/study/transparency.hpp, issue 32): on a known 1-DOF
// mass-spring-damper it returns the analytic impedance; on the unpowered exoskeleton the model's
// Cartesian mass; and a law that adds a known mass is measured as adding it.
#include "transparency.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "exo/scenario/scenario.hpp"

namespace {

using exo::study::Complex;
constexpr double kPi = 3.14159265358979323846;

struct Msd {
  double m = 2.0, b = 15.0, k = 400.0;
};

// m x'' = F - b x' - k x with F the multisine, RK4 at 10 kHz, sampled at 1 kHz after each step
// of 1 ms; noise_n: white noise added to the recorded force (a sensor would have it).
void Simulate(const Msd& p, const exo::study::Multisine& f, double duration_s, double noise_n,
              std::vector<double>* force, std::vector<double>* velocity) {
  double x = 0, v = 0, t = 0;
  const double h = 1e-4;
  std::mt19937_64 random(5);
  std::normal_distribution<double> noise(0.0, noise_n > 0 ? noise_n : 1.0);
  const auto acc = [&](double tt, double xx, double vv) {
    return (f.Value(tt) - p.b * vv - p.k * xx) / p.m;
  };
  const auto ticks = static_cast<long>(std::llround(duration_s / 1e-3));
  for (long n = 0; n < ticks; ++n) {
    for (int s = 0; s < 10; ++s) {
      const double k1x = v, k1v = acc(t, x, v);
      const double k2x = v + h / 2 * k1v, k2v = acc(t + h / 2, x + h / 2 * k1x, v + h / 2 * k1v);
      const double k3x = v + h / 2 * k2v, k3v = acc(t + h / 2, x + h / 2 * k2x, v + h / 2 * k2v);
      const double k4x = v + h * k3v, k4v = acc(t + h, x + h * k3x, v + h * k3v);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      t += h;
    }
    force->push_back(f.Value(t) + (noise_n > 0 ? noise(random) : 0.0));
    velocity->push_back(v);
  }
}

// Z at every line from `periods` periods after `settle_s`.
std::vector<Complex> Estimate(const exo::study::Multisine& f, const std::vector<double>& force,
                              const std::vector<double>& velocity, double settle_s, int periods,
                              std::vector<double>* coherence) {
  const auto n = static_cast<std::size_t>(std::llround(f.period_s / 1e-3));
  const auto first = static_cast<std::size_t>(std::llround(settle_s / 1e-3));
  std::vector<std::vector<Complex>> fs(f.harmonics.size()), vs(f.harmonics.size());
  for (int p = 0; p < periods; ++p) {
    const auto a = exo::study::LineSpectrum(force, first + p * n, n, f.harmonics);
    const auto b = exo::study::LineSpectrum(velocity, first + p * n, n, f.harmonics);
    for (std::size_t l = 0; l < f.harmonics.size(); ++l) {
      fs[l].push_back(a[l]);
      vs[l].push_back(b[l]);
    }
  }
  std::vector<Complex> z;
  for (std::size_t l = 0; l < f.harmonics.size(); ++l) {
    const exo::study::LineEstimate e = exo::study::H1(vs[l], fs[l]);
    z.push_back(e.h);
    if (coherence != nullptr) coherence->push_back(e.coherence);
  }
  return z;
}

}  // namespace

TEST_CASE("multisine: log-spaced lines on the period's grid, periodic, seeded phases") {
  const auto m = exo::study::MakeMultisine(0.2, 20, 30, 5, 0.1, 32);
  REQUIRE(m.harmonics.front() == 1);
  REQUIRE(m.harmonics.back() == 100);
  for (std::size_t i = 1; i < m.harmonics.size(); ++i) REQUIRE(m.harmonics[i] > m.harmonics[i - 1]);
  REQUIRE_THAT(m.Value(1.234), Catch::Matchers::WithinAbs(m.Value(1.234 + 5), 1e-9));
  REQUIRE(m.phase_rad == exo::study::MakeMultisine(0.2, 20, 30, 5, 0.1, 32).phase_rad);
  REQUIRE(m.phase_rad != exo::study::MakeMultisine(0.2, 20, 30, 5, 0.1, 33).phase_rad);
}

TEST_CASE("transparency estimator: a known mass-spring-damper within 2 % and 2 degrees") {
  const Msd p;
  const auto f = exo::study::MakeMultisine(0.2, 20, 30, 5, 0.2, 32);
  std::vector<double> force, velocity;
  // Noise on the force half the line amplitude: a single period is off by more than the
  // tolerance at the lines where |Z| is small; the averaged H1 over 8 periods is not.
  Simulate(p, f, 2 + 8 * 5, 0.1, &force, &velocity);
  std::vector<double> coherence;
  const std::vector<Complex> z = Estimate(f, force, velocity, 2, 8, &coherence);
  std::vector<double> f_hz;
  for (std::size_t l = 0; l < f.harmonics.size(); ++l) f_hz.push_back(f.FrequencyHz(l));
  for (std::size_t l = 0; l < z.size(); ++l) {
    const double w = 2 * kPi * f_hz[l];
    const Complex analytic(p.b, p.m * w - p.k / w);
    INFO("f " << f_hz[l] << " Hz: Z " << z[l] << ", analytic " << analytic);
    REQUIRE(std::abs(std::abs(z[l]) / std::abs(analytic) - 1) < 0.02);
    REQUIRE(std::abs(std::arg(z[l] / analytic)) * 180 / kPi < 2.0);
    REQUIRE(coherence[l] > 0.9);
  }
  const auto fit = exo::study::FitMassDamperSpring(f_hz, z, 0.5, 5);
  REQUIRE(fit.points >= 5);
  REQUIRE_THAT(fit.mass_kg, Catch::Matchers::WithinRel(p.m, 0.02));
  REQUIRE_THAT(fit.damping_nsm, Catch::Matchers::WithinRel(p.b, 0.02));
  REQUIRE_THAT(fit.stiffness_nm, Catch::Matchers::WithinRel(p.k, 0.02));
}

TEST_CASE("transparency: the 3x3 estimate returns a known matrix through a coupled load") {
  // F = Z0 v exactly, with v made of three experiments: the diagonal of the estimate is Z0's,
  // while each axis's own ratio F_a / v_a is not (the cross terms).
  Eigen::Matrix<Complex, 3, 3> z0;
  z0 << Complex(10, 3), Complex(2, -1), Complex(0, 0.5), Complex(2, -1), Complex(20, 4),
      Complex(1, 0), Complex(0, 0.5), Complex(1, 0), Complex(5, -2);
  std::vector<std::vector<exo::study::Spectrum3>> f(3), v(3);
  for (int e = 0; e < 3; ++e) {
    for (int p = 0; p < 2; ++p) {
      exo::study::Spectrum3 ve;
      ve << Complex(0.1 * (e == 0) + 0.02 * p, 0.01), Complex(0.1 * (e == 1), -0.03 * p),
          Complex(0.1 * (e == 2) + 0.01, 0.02);
      v[e].push_back(ve);
      f[e].push_back(z0 * ve);
    }
  }
  const auto z = exo::study::ImpedanceMatrix(f, v);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) REQUIRE(std::abs(z(i, j) - z0(i, j)) < 1e-9);
  }
}

namespace {
exo::study::Scenario S1() {
  return exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
}
// s1 with the gearboxes' Coulomb friction off. The plant smooths it as tanh(q' / 0.02 rad/s), so at
// the cuff velocities of a small multisine (a few mm/s) it is a 13.5 N m s/rad damper on each joint
// that holds the joints it can and leaves the others to move: the felt mass is then that of a
// partly locked arm (12.6 kg along x on s1 with it, 1.45 kg without), and it depends on the
// amplitude. The estimator is checked on the linear device; docs/results.md reports both.
exo::study::Scenario S1Linear() {
  exo::study::Scenario s = S1();
  s.coulomb_nm.setZero();
  return s;
}
exo::study::TransparencyOptions Quick() {
  exo::study::TransparencyOptions o;
  o.check_linearity = false;
  o.breakaway = false;
  return o;
}
}  // namespace

TEST_CASE("transparency: the unpowered exoskeleton's apparent mass is the model's Cartesian mass",
          "[long]") {
  const exo::study::Scenario s1 = S1Linear();
  exo::study::TransparencyOptions o = Quick();
  o.fit_low_hz = 0.5;
  o.fit_high_hz = 1.0;
  const auto r = exo::study::MeasureTransparency(s1, exo::study::ParseSubject("unpowered"), o);
  REQUIRE_FALSE(r.faulted);
  const Eigen::Matrix3d model = exo::study::CartesianMass(exo::study::MakePlantParams(s1), s1.q0);
  for (int a = 0; a < 3; ++a) {
    INFO("axis " << a << ": measured " << r.axes[a].apparent_mass_kg << " kg, model " << model(a, a)
                 << " kg, the axis's own ratio " << r.axes[a].siso_mass_kg);
    REQUIRE_THAT(r.axes[a].apparent_mass_kg, Catch::Matchers::WithinRel(model(a, a), 0.10));
  }
}

TEST_CASE("transparency: a law that adds 1 kg of Cartesian mass is measured as adding it",
          "[long]") {
  const exo::study::Scenario s1 = S1Linear();
  const exo::study::TransparencyOptions o = Quick();
  exo::study::TransparencySubject plain = exo::study::ParseSubject("host-gravity");
  exo::study::TransparencySubject heavy = plain;
  heavy.extra_mass_kg = 1.0;
  const auto a = exo::study::MeasureTransparency(s1, plain, o);
  const auto b = exo::study::MeasureTransparency(s1, heavy, o);
  for (int axis = 0; axis < 3; ++axis) {
    const double added = b.axes[axis].apparent_mass_kg - a.axes[axis].apparent_mass_kg;
    INFO("axis " << axis << ": plain " << a.axes[axis].apparent_mass_kg << " kg, with 1 kg added "
                 << b.axes[axis].apparent_mass_kg << " kg");
    REQUIRE_THAT(added, Catch::Matchers::WithinAbs(1.0, 0.1));
  }
}
