// SPDX-License-Identifier: MIT
// The fixed-point firmware (Q11.20, the Cortex-M3 build) in the in-process closed loop against the
// double firmware, both AFITSM variants on s1-s3 with their default parameters: ISE, CE and peak
// torque within 5 % (the wearable variant's ISE within 20 %), and the torque commands within 5 N m
// of each other at every tick (the sliding surfaces of the two runs cross zero at different ticks,
// and each crossing flips the switching term, so the bound is the switching amplitude, not the
// rounding; tests/target/fixed_step_main.cpp bounds the rounding open loop, 0.01 N m off the
// surface).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace {

struct Run {
  exo::study::RunResult result;
  std::vector<Eigen::Matrix<double, 5, 1>> torque;
  double peak_torque = 0;
};

Run RunWith(const exo::study::Scenario& scenario, exo::study::RunScalar scalar,
            exo::control::ControllerKind kind) {
  Run run;
  exo::study::RunOptions options;
  options.controller = kind;
  options.scalar = scalar;
  options.limits = exo::study::StudyLimits();
  options.keep_samples = false;
  options.on_tick = [&run](const exo::app::TickReport& report, const exo::plant::PlantPeer&) {
    run.torque.push_back(report.control.torque);
    run.peak_torque = std::max(run.peak_torque, report.control.torque.cwiseAbs().maxCoeff());
  };
  run.result = exo::study::RunInProcess(scenario, options);
  return run;
}

double RelativeChange(double fixed, double reference) {
  return std::fabs(fixed / reference - 1.0);
}

}  // namespace

TEST_CASE("fixed-point firmware: s1-s3 closed loop within 5 % of double",
          "[unit][study][fixed][long]") {
  for (const auto kind :
       {exo::control::ControllerKind::kAfitsmc, exo::control::ControllerKind::kAfitsmcPaper})
    for (const char* name : {"s1", "s2", "s3"}) {
      const exo::study::Scenario scenario =
          exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + name + ".toml");
      const Run reference = RunWith(scenario, exo::study::RunScalar::kDouble, kind);
      const Run fixed = RunWith(scenario, exo::study::RunScalar::kFixed, kind);
      REQUIRE(fixed.torque.size() == reference.torque.size());
      double worst = 0;
      for (std::size_t k = 0; k < fixed.torque.size(); ++k) {
        worst = std::max(worst, (fixed.torque[k] - reference.torque[k]).cwiseAbs().maxCoeff());
      }
      const auto& a = fixed.result.metrics;
      const auto& b = reference.result.metrics;
      std::printf(
          "closed loop fixed vs double, %s %s: ISE %+.2f %%, CE %+.2f %%, peak torque %+.2f %%, "
          "max |dtau| %.3g N m\n",
          exo::control::ControllerName(kind), name, 100 * (a.ise / b.ise - 1),
          100 * (a.ce / b.ce - 1), 100 * (fixed.peak_torque / reference.peak_torque - 1), worst);
      INFO(exo::control::ControllerName(kind) << " " << name);
      // The wearable law's adaptation moves its centres by a few LSB of Q11.20 per tick (dead zone,
      // leak): its ISE, about half the paper's, differs by up to 16 % between the scalars
      // (docs/performance.md; a wider accumulator for the centres is open).
      const double ise_bound = kind == exo::control::ControllerKind::kAfitsmc ? 0.20 : 0.05;
      CHECK(RelativeChange(a.ise, b.ise) <= ise_bound);
      CHECK(RelativeChange(a.ce, b.ce) <= 0.05);
      CHECK(RelativeChange(fixed.peak_torque, reference.peak_torque) <= 0.05);
      CHECK(worst <= 5.0);
      CHECK(fixed.result.fault_tick < 0);
      CHECK(fixed.result.finite);
    }
}
