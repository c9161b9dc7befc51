// SPDX-License-Identifier: MIT
// The fixed-point firmware (Q11.20, the Cortex-M3 build) in the in-process closed loop against the
// double firmware, both AFITSM variants on s1-s3 with their default parameters: ISE, CE and peak
// torque within 5 % (means over sensor-noise seeds), and the torque commands within 5 N m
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
  options.study_limits = true;
  options.keep_samples = false;
  options.on_tick = [&run](const exo::app::TickReport& report, const exo::plant::PlantPeer&) {
    run.torque.push_back(report.control.torque);
    run.peak_torque = std::max(run.peak_torque, report.control.torque.cwiseAbs().maxCoeff());
  };
  run.result = exo::study::RunInProcess(scenario, options);
  return run;
}

struct Mean {
  double ise = 0, ce = 0, peak_torque = 0;
  int n = 0;
  void Add(const Run& run) {
    ++n;
    ise += (run.result.metrics.ise - ise) / n;
    ce += (run.result.metrics.ce - ce) / n;
    peak_torque += (run.peak_torque - peak_torque) / n;
  }
};

double RelativeChange(double fixed, double reference) {
  return std::fabs(fixed / reference - 1.0);
}

}  // namespace

// One run is one noise realisation, and the closed loop amplifies a rounding difference into a
// different trajectory: single runs of the same scalar with two sensor seeds differ by more than
// 5 % (s2: ISE 0.022 to 0.028 over seeds 3-7). The comparison is therefore of the means over
// kSeeds realisations, the same seeds for both scalars.
constexpr int kSeeds = 3;

TEST_CASE("fixed-point firmware: s1-s3 closed loop within 5 % of double",
          "[unit][study][fixed][long]") {
  for (const auto kind :
       {exo::control::ControllerKind::kAfitsmc, exo::control::ControllerKind::kAfitsmcPaper})
    for (const char* name : {"s1", "s2", "s3"}) {
      exo::study::Scenario scenario =
          exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + name + ".toml");
      const std::uint64_t first_seed = scenario.seed;
      Mean fixed, reference;
      double worst = 0;
      for (int i = 0; i < kSeeds; ++i) {
        scenario.seed = first_seed + static_cast<std::uint64_t>(i);
        const Run a = RunWith(scenario, exo::study::RunScalar::kFixed, kind);
        const Run b = RunWith(scenario, exo::study::RunScalar::kDouble, kind);
        REQUIRE(a.torque.size() == b.torque.size());
        for (std::size_t k = 0; k < a.torque.size(); ++k) {
          worst = std::max(worst, (a.torque[k] - b.torque[k]).cwiseAbs().maxCoeff());
        }
        CHECK(a.result.fault_tick < 0);
        CHECK(a.result.finite);
        fixed.Add(a);
        reference.Add(b);
      }
      std::printf(
          "closed loop fixed vs double, %s %s (mean of %d seeds): ISE %+.2f %%, CE %+.2f %%, peak "
          "torque %+.2f %%, max |dtau| %.3g N m\n",
          exo::control::ControllerName(kind), name, kSeeds, 100 * (fixed.ise / reference.ise - 1),
          100 * (fixed.ce / reference.ce - 1),
          100 * (fixed.peak_torque / reference.peak_torque - 1), worst);
      INFO(exo::control::ControllerName(kind) << " " << name);
      CHECK(RelativeChange(fixed.ise, reference.ise) <= 0.05);
      CHECK(RelativeChange(fixed.ce, reference.ce) <= 0.05);
      CHECK(RelativeChange(fixed.peak_torque, reference.peak_torque) <= 0.05);
      CHECK(worst <= 5.0);
    }
}
