// SPDX-License-Identifier: MIT
// Every controller on the 1-DOF lever with a cuff spring (one_dof.hpp): bounded interaction,
// sliding variables in a band, adapted gains in their bounds, finite output at e = s = 0, no NaN
// torque from a NaN measurement, zero allocations.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>

#include "alloc_counter.hpp"
#include "exo/control/controller_instances.hpp"
#include "exo/core/fixed.hpp"
#include "one_dof.hpp"

using exo::Status;
using exo::control::ControllerKind;
using exo::control::ControllerName;
using Params = exo::control::ControllerParams<double, 1>;

TEST_CASE("survey", "[.survey]") {
  for (const auto kind : exo::control::kAllControllers) {
    const auto run = exo::test::RunOneDof(kind, Params{});
    std::printf(
        "%-10s ise %.4f peak_late %.3f mean|s| %.4f g1 [%.3f %.3f] g2 [%.3f %.3f] finite %d\n",
        ControllerName(kind), run.ise, run.peak_force_late, run.mean_surface_late, run.gain1_min,
        run.gain1_max, run.gain2_min, run.gain2_max, run.finite);
  }
}

TEST_CASE("every controller keeps the 1-DOF interaction bounded", "[unit][controllers][long]") {
  const auto floor = exo::test::RunOneDof(ControllerKind::kGravity, Params{});
  REQUIRE(floor.finite);
  for (const auto kind : exo::control::kAllControllers) {
    INFO(ControllerName(kind));
    const auto run = exo::test::RunOneDof(kind, Params{});
    REQUIRE(run.status == Status::kOk);
    CHECK(run.finite);
    CHECK(run.peak_force_late < 5.0);  // N, second half of the run
  }
  // The controllers meant to be worn beat gravity compensation alone (ISE about 0.19 here); SMC,
  // FITSMC and AFITSMC-paper with the paper's bang-bang gains need not (docs/results.md).
  for (const auto kind : {ControllerKind::kAfitsmc, ControllerKind::kPassivity,
                          ControllerKind::kAfsmc, ControllerKind::kAdmittance}) {
    INFO(ControllerName(kind));
    const auto run = exo::test::RunOneDof(kind, Params{});
    CHECK(run.ise < floor.ise);
    CHECK(run.peak_force_late < floor.peak_force_late);
  }
  const auto afitsmc = exo::test::RunOneDof(ControllerKind::kAfitsmc, Params{});
  CHECK(afitsmc.ise < 0.25 * floor.ise);
}

// Five minutes with the same input throughout: the wearable law neither drifts nor climbs to its
// gain limits; the paper's law, on the same run, does (so this test can fail).
TEST_CASE("over 300 s the wearable AFITSMC holds its performance and the paper's drifts",
          "[unit][controllers][long]") {
  const Params p;
  const double k1_max = p.sliding.adapt_k1.gain_max;
  const double k2_max = p.sliding.adapt_k2.gain_max;
  const auto wearable = exo::test::RunOneDof(ControllerKind::kAfitsmc, p, 300.0);
  REQUIRE(wearable.finite);
  std::printf("300 s, wearable: K1 peak %.3g, K2 peak %.3g, ISE first 60 s %.4g, last 60 s %.4g\n",
              wearable.gain1_peak, wearable.gain2_peak, wearable.ise_first60, wearable.ise_last60);
  CHECK(wearable.gain1_peak < 0.8 * k1_max);
  CHECK(wearable.gain2_peak < 0.8 * k2_max);
  CHECK(wearable.ise_last60 <= 1.5 * wearable.ise_first60);
  const auto paper = exo::test::RunOneDof(ControllerKind::kAfitsmcPaper, p, 300.0);
  REQUIRE(paper.finite);
  INFO("paper: K1 peak " << paper.gain1_peak << ", ISE first 60 s " << paper.ise_first60
                         << ", last 60 s " << paper.ise_last60);
  CHECK((paper.gain1_peak >= 0.8 * k1_max || paper.ise_last60 > 1.5 * paper.ise_first60));
}

// The user leans on an end stop for 10 s, then lets go: the wearable law's feedback term stays
// below the torque limit while held and has let go 1 s after the release; the paper's does not.
TEST_CASE("windup: holding against a stop stores no torque for later",
          "[unit][controllers][long]") {
  const Params p;
  const double limit = p.feedforward.torque_limit_nm[0];
  auto push = [](double t) { return Eigen::Vector3d(0, (t >= 1.0 && t < 11.0) ? 3.0 : 0.0, 0); };
  auto peak = [](const std::vector<double>& v, double from_s, double to_s) {
    double m = 0;
    for (std::size_t k = static_cast<std::size_t>(from_s * 1000);
         k < v.size() && k < static_cast<std::size_t>(to_s * 1000); ++k) {
      m = std::max(m, std::fabs(v[k]));
    }
    return m;
  };
  const auto wearable = exo::test::RunOneDof(ControllerKind::kAfitsmc, p, 14.0, {}, push, 0.02);
  REQUIRE(wearable.finite);
  const double held = peak(wearable.feedback_nm, 1.0, 11.0);
  const double after = peak(wearable.feedback_nm, 12.0, 14.0);
  std::printf("windup, wearable: feedback while held %.3g N m, from 1 s after the release %.3g\n",
              held, after);
  CHECK(held > 0.5);  // the push did wind the operators up
  CHECK(held <= limit);
  CHECK(after < 1.0);
  const auto paper = exo::test::RunOneDof(ControllerKind::kAfitsmcPaper, p, 14.0, {}, push, 0.02);
  INFO("paper: feedback while held " << peak(paper.feedback_nm, 1.0, 11.0) << " N m, after "
                                     << peak(paper.feedback_nm, 12.0, 14.0));
  CHECK(peak(paper.feedback_nm, 12.0, 14.0) >= 1.0);
}

// The admittance reference of passivity and admittance: a user pushing 1 N m against an obstacle
// for 10 s (the arm does not move) drives the reference no further than its lead bound, so the
// tracking torque it stores stays bounded; without the bound (an infinite one) it would run on at
// e / B_v = 2 rad/s, 20 rad in all.
TEST_CASE("windup: the admittance reference leads a blocked arm by its bound at most",
          "[unit][controllers]") {
  using Joint = Eigen::Matrix<double, 5, 1>;
  const Joint inertia = Joint::Constant(0.05), damping = Joint::Constant(0.5);
  const Joint q = Joint::Constant(0.3), still = Joint::Zero();
  const Joint push = Joint::Constant(1.0);
  exo::control::AdmittanceReference<double, 5> bounded, unbounded;
  for (int k = 0; k < 10000; ++k) {
    (void)bounded.Update(push, q, still, inertia, damping, 0.1, 1e-3);
    (void)unbounded.Update(push, q, still, inertia, damping, 1e9, 1e-3);
  }
  std::printf("windup, admittance reference: lead after 10 s %.3f rad bounded, %.1f rad without\n",
              (bounded.position() - q).maxCoeff(), (unbounded.position() - q).maxCoeff());
  CHECK((bounded.position() - q).cwiseAbs().maxCoeff() <= 0.1 + 1e-12);
  CHECK(bounded.velocity().cwiseAbs().maxCoeff() == 0.0);  // held at the bound: not pushing on
  CHECK((unbounded.position() - q).maxCoeff() > 10.0);
  // Released, the reference comes back with the arm at once: nothing stored.
  const Joint no_push = Joint::Zero();
  (void)bounded.Update(no_push, q, still, inertia, damping, 0.1, 1e-3);
  CHECK((bounded.position() - q).cwiseAbs().maxCoeff() <= 0.1 + 1e-12);
}

// Joint 5 after a wall contact: its column of J is zero, so its error is -tau_d, and 0 once the
// wall lets go, whatever the joint does. AFSMC's leaks let go of what the contact left in its
// integral and adaptation; without them the held torque stays and grows (it ran the joint across
// its range: docs/results.md, the virtual walls). In Q11.20 too, where a decrement under half an
// LSB rounds to nothing (without the one-LSB floor the torque stalled at 0.069 N m). The walls
// are on every joint at once (here, with no cuff force, every joint's error is -tau_d): each
// joint's law is its own, so one run checks all five.
namespace {

struct AfsmcRelease {
  // |u_j - G_j| per joint at the release and 99.5 s later [N m]
  std::array<double, 5> at_release_nm{}, after_nm{};
};

template <typename Scalar>
AfsmcRelease ReleaseEveryJoint(const exo::control::AfsmcParams<Scalar>& afsmc) {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::Measurements<Scalar, 5> m;
  m.q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  Eigen::Matrix<double, 5, 1> q, still = Eigen::Matrix<double, 5, 1>::Zero();
  q << 0.4, 0.4, -0.1, -0.1, 0.1;
  const Eigen::Matrix<double, 5, 1> gravity = exo::model::EvaluateModel(chain, q, still).gravity;
  exo::control::ControllerParams<Scalar, 5> p;
  p.afsmc = afsmc;
  static exo::control::Controller<Scalar, 5> controller;  // large: off the stack
  REQUIRE(controller.Configure(ControllerKind::kAfsmc, chain.Cast<Scalar>(), p) == Status::kOk);
  AfsmcRelease r;
  for (int k = 0; k < 100000; ++k) {  // 0.5 s in walls pushing 1 N m, then 99.5 s free
    m.desired_interaction_nm.setConstant(Scalar(k < 500 ? 1.0 : 0.0));
    const auto out = controller.Step(m, Scalar(1e-3));
    REQUIRE(out.status == Status::kOk);
    for (int j = 0; j < 5; ++j) {
      const double held = std::fabs(static_cast<double>(out.torque[j]) - gravity[j]);
      if (k == 500) r.at_release_nm[j] = held;
      r.after_nm[j] = held;
    }
  }
  return r;
}

template <typename Scalar>
void CheckAfsmcLetsGo(const char* scalar, double residue_nm) {
  const AfsmcRelease leaky = ReleaseEveryJoint<Scalar>({});
  exo::control::AfsmcParams<Scalar> unleaky;
  unleaky.integral_leak_per_s = Scalar(0);
  unleaky.adaptation_leak_per_s = Scalar(0);
  const AfsmcRelease held = ReleaseEveryJoint<Scalar>(unleaky);
  for (int j = 0; j < 5; ++j) {
    std::printf(
        "AFSMC joint %d after a wall, %s: %.3g N m at the release, %.3g 99.5 s later (%.3g "
        "and %.3g without the leaks)\n",
        j + 1, scalar, leaky.at_release_nm[j], leaky.after_nm[j], held.at_release_nm[j],
        held.after_nm[j]);
    INFO(scalar << ", joint " << j + 1);
    CHECK(leaky.at_release_nm[j] > 0.1);
    CHECK(leaky.after_nm[j] < residue_nm);
    CHECK(held.after_nm[j] >= held.at_release_nm[j]);  // what the leaks are for
  }
}

}  // namespace

TEST_CASE("AFSMC lets go of an error that stops answering the joint", "[unit][controllers]") {
  CheckAfsmcLetsGo<double>("double", 0.002);
  // Q11.20: the model's gravity is rounded once; its residue is the rounding's, not a held torque.
  CheckAfsmcLetsGo<exo::Q20>("Q11.20", 0.002);
}

TEST_CASE("sliding variables reach a band around zero", "[unit][controllers][long]") {
  for (const auto kind : {ControllerKind::kSmc, ControllerKind::kFitsmc, ControllerKind::kAfitsmc,
                          ControllerKind::kAfsmc, ControllerKind::kPassivity}) {
    INFO(ControllerName(kind));
    const auto run = exo::test::RunOneDof(kind, Params{});
    CHECK(run.mean_surface_late < 0.5);
  }
}

TEST_CASE("adapted gains stay inside their bounds", "[unit][controllers][long]") {
  Params p;
  // Fast adaptation and tight bounds, so that the bounds are actually reached.
  p.sliding.adapt_k1.rate = 500;
  p.sliding.adapt_k1.gain_max = 2;
  p.sliding.adapt_k2.rate = 500;
  p.sliding.adapt_k2.gain_max = 1;
  // The wearable law starts from its own initial gains, which must lie inside the bounds.
  p.sliding.wearable_k1_initial = std::min(p.sliding.wearable_k1_initial, 2.0);
  p.sliding.wearable_k2_initial = std::min(p.sliding.wearable_k2_initial, 1.0);
  p.afsmc.rate_gain = 500;
  p.afsmc.gain_max = 1.5;
  // The paper's law only grows: it reaches its bounds and stays inside them.
  const auto afitsmc = exo::test::RunOneDof(ControllerKind::kAfitsmcPaper, p);
  CHECK(afitsmc.finite);
  CHECK(afitsmc.gain1_min >= 0.0);
  CHECK(afitsmc.gain1_max <= 2.0 + 1e-12);
  CHECK(afitsmc.gain1_max > 1.9);  // it did get there
  CHECK(afitsmc.gain2_min >= 0.0);
  CHECK(afitsmc.gain2_max <= 1.0 + 1e-12);
  const auto wearable = exo::test::RunOneDof(ControllerKind::kAfitsmc, p);
  REQUIRE(wearable.status == exo::Status::kOk);  // a refused configuration runs nothing
  CHECK(wearable.finite);
  CHECK(wearable.gain1_min >= 0.0);
  CHECK(wearable.gain1_max <= 2.0 + 1e-12);
  CHECK(wearable.gain2_max <= 1.0 + 1e-12);
  const auto afsmc = exo::test::RunOneDof(ControllerKind::kAfsmc, p);
  CHECK(afsmc.finite);
  CHECK(afsmc.gain1_min >= 0.0);
  CHECK(afsmc.gain1_max <= 1.5 + 1e-12);
  const auto passivity = exo::test::RunOneDof(ControllerKind::kPassivity, p);
  CHECK(passivity.gain1_min >= p.passivity.scale_min);
  CHECK(passivity.gain1_max <= p.passivity.scale_max);
}

TEST_CASE("the wearable law starts from its own initial gains, the paper's law from the paper's",
          "[unit][controllers]") {
  Params p;
  p.sliding.wearable_k1_initial = 1.0;
  p.sliding.wearable_k2_initial = 0.7;
  // At rest with no push |s| stays inside the wearable law's dead zone: its gains stay where they
  // started.
  const exo::test::OneDofHuman rest = [](double) { return Eigen::Vector3d::Zero(); };
  const auto wearable = exo::test::RunOneDof(ControllerKind::kAfitsmc, p, 2.0, {}, rest);
  REQUIRE(wearable.status == exo::Status::kOk);
  CHECK(wearable.gain1_min == Approx(1.0).epsilon(0.01));
  CHECK(wearable.gain1_max == Approx(1.0).epsilon(0.01));
  CHECK(wearable.gain2_min == Approx(0.7).epsilon(0.01));
  const auto paper = exo::test::RunOneDof(ControllerKind::kAfitsmcPaper, p, 2.0, {}, rest);
  REQUIRE(paper.status == exo::Status::kOk);
  CHECK(paper.gain1_min >= p.sliding.adapt_k1.initial_gain);
  CHECK(paper.gain1_min < 0.9);  // from 0.5: the wearable law's initial gains are not the paper's
  // A wearable initial gain outside the adaptation's bounds is refused.
  p.sliding.wearable_k1_initial = p.sliding.adapt_k1.gain_max + 1.0;
  CHECK(exo::test::RunOneDof(ControllerKind::kAfitsmc, p, 0.01).status != exo::Status::kOk);
}

// The spec's formula, not the code's: beyond the layer g (|s| - phi), the excess clamped to the
// width, with a fifth of g on joint 5 (the forearm's AK60-6, a tenth of the others' inertia), and
// nothing inside the layer. The twins differ in the outside-layer gain only, so their first
// commands differ by exactly that share.
TEST_CASE("beyond its boundary layer the wearable switching adds g (|s| - phi), bounded",
          "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::ControllerParams<double, 5> with;
  with.sliding.port.enabled = false;         // the layer's scale would hide the law's own output
  with.sliding.oscillation_monitor = false;  // a first tick's step would widen the layer
  with.sliding.outside_layer_gain = 3.0;
  with.sliding.outside_layer_width_nm = 0.5;
  exo::control::ControllerParams<double, 5> without = with;
  without.sliding.outside_layer_gain = 0.0;
  const double phi = with.sliding.boundary_layer_nm;
  const double width = with.sliding.outside_layer_width_nm;
  const std::array<double, 5> joint_share = {1.0, 1.0, 1.0, 1.0, 0.2};
  int inside = 0, ramp = 0, clamped = 0;  // joints seen in each part of the characteristic
  for (const double force_n : {0.05, 0.2, 0.5, 1.0, 2.0, 4.0, 8.0, -3.0}) {
    exo::control::Measurements<double, 5> m;
    m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
    m.cuff_force << 0.6 * force_n, -0.3 * force_n, force_n;
    exo::control::Controller<double, 5> a, b;
    REQUIRE(a.Configure(ControllerKind::kAfitsmc, chain, with) == Status::kOk);
    REQUIRE(b.Configure(ControllerKind::kAfitsmc, chain, without) == Status::kOk);
    const auto out_a = a.Step(m, 1e-3);
    const auto out_b = b.Step(m, 1e-3);
    REQUIRE(out_a.status == Status::kOk);
    REQUIRE(out_b.status == Status::kOk);
    REQUIRE((out_a.surface - out_b.surface).cwiseAbs().maxCoeff() == 0.0);
    for (int i = 0; i < 5; ++i) {
      const double s = out_a.surface[i];
      const double excess = std::clamp(std::abs(s) - phi, 0.0, width);
      const double expected = 3.0 * joint_share[i] * excess * (s > 0 ? 1.0 : -1.0);
      INFO("force " << force_n << " N, joint " << i + 1 << ", s " << s << " N m");
      CHECK(out_a.torque[i] - out_b.torque[i] == Approx(expected).margin(1e-9));
      inside += std::abs(s) < phi ? 1 : 0;
      ramp += std::abs(s) > phi && std::abs(s) < phi + width ? 1 : 0;
      clamped += std::abs(s) > phi + width ? 1 : 0;
    }
  }
  // The forces reach every part of the characteristic.
  CHECK(inside > 0);
  CHECK(ramp > 0);
  CHECK(clamped > 0);
  // A negative gain or width is refused.
  exo::control::Controller<double, 5> refused;
  with.sliding.outside_layer_gain = -1.0;
  CHECK(refused.Configure(ControllerKind::kAfitsmc, chain, with) != Status::kOk);
  with.sliding.outside_layer_gain = 3.0;
  with.sliding.outside_layer_width_nm = -0.1;
  CHECK(refused.Configure(ControllerKind::kAfitsmc, chain, with) != Status::kOk);
}

TEST_CASE("inertia compensation with the estimated acceleration stays stable",
          "[unit][controllers][long]") {
  for (const double kappa : {0.0, 0.5, 1.0}) {
    for (const double cutoff : {10.0, 20.0, 50.0}) {
      Params p;
      p.feedforward.inertia_factor = kappa;
      p.feedforward.acceleration_cutoff_hz = cutoff;
      INFO("kappa " << kappa << " cutoff " << cutoff);
      const auto run = exo::test::RunOneDof(ControllerKind::kAfitsmc, p);
      CHECK(run.finite);
      CHECK(run.peak_force_late < 2.0);
    }
  }
}

TEST_CASE("e = 0 and s = 0 give finite outputs: the model torque", "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::Measurements<double, 5> m;
  m.q << 0.4, 0.4, -0.1, -0.1, 0.1;  // at rest, no cuff force: e = 0, s = 0
  const auto gravity = exo::model::EvaluateModel(chain, m.q, m.qd).gravity;
  for (const auto kind : exo::control::kAllControllers) {
    INFO(ControllerName(kind));
    exo::control::Controller<double, 5> controller;
    REQUIRE(controller.Configure(kind, chain, exo::control::ControllerParams<double, 5>{}) ==
            Status::kOk);
    const auto out = controller.Step(m, 1e-3);
    REQUIRE(out.status == Status::kOk);
    CHECK(out.torque.allFinite());
    CHECK(out.error.cwiseAbs().maxCoeff() == 0.0);
    CHECK(out.surface.cwiseAbs().maxCoeff() < 1e-12);
    // Nothing but the model acts: gravity (the gravity and admittance references add their
    // friction term, which is zero at rest).
    CHECK((out.torque - gravity).cwiseAbs().maxCoeff() < 1e-9);
  }
}

// A reconfiguration that is refused, even by a check deep in the law (an operator's design, an
// adaptation's bounds), changes nothing: the controller keeps its kind, parameters and state and
// goes on exactly as an untouched twin.
TEST_CASE("a refused reconfiguration leaves the running configuration untouched",
          "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  using Params5 = exo::control::ControllerParams<double, 5>;
  Params5 too_many_sections;  // beyond the operators' capacity of 21: refused by the design
  too_many_sections.sliding.sections = 22;
  Params5 bad_adaptation;  // K2's bounds inverted: refused by the adaptation, after the operators
  bad_adaptation.sliding.adapt_k2.gain_max = -1;
  Params5 bad_limit;  // refused by the feedforward
  bad_limit.feedforward.torque_limit_nm[3] = 0;
  exo::control::Measurements<double, 5> m;
  m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
  m.qd << 0.1, -0.2, 0.3, 0.0, 0.1;
  m.cuff_force << 1.0, -0.5, 0.2;
  for (const auto running : exo::control::kAllControllers) {
    for (const auto next : {ControllerKind::kAfitsmc, ControllerKind::kAfitsmcPaper,
                            ControllerKind::kFitsmc, ControllerKind::kPassivity}) {
      for (const Params5* bad : {&too_many_sections, &bad_adaptation, &bad_limit}) {
        const bool refusable = bad != &bad_adaptation || next == ControllerKind::kAfitsmc ||
                               next == ControllerKind::kAfitsmcPaper;
        if (!refusable) {
          continue;
        }
        if (bad == &too_many_sections && next == ControllerKind::kPassivity) {
          continue;  // passivity has no operators
        }
        INFO(ControllerName(running) << " -> " << ControllerName(next));
        exo::control::Controller<double, 5> controller, twin;
        REQUIRE(controller.Configure(running, chain, {}) == Status::kOk);
        REQUIRE(twin.Configure(running, chain, {}) == Status::kOk);
        for (int k = 0; k < 200; ++k) {
          controller.Step(m, 1e-3);
          twin.Step(m, 1e-3);
        }
        CHECK(controller.Configure(next, chain, *bad) != Status::kOk);
        CHECK(controller.kind() == running);
        double worst = 0;
        for (int k = 0; k < 200; ++k) {
          worst = std::max(
              worst,
              (controller.Step(m, 1e-3).torque - twin.Step(m, 1e-3).torque).cwiseAbs().maxCoeff());
        }
        CHECK(worst == 0.0);
      }
    }
  }
}

// A step of 2 ms (the loop after a skipped tick) advances the fractional operators by two
// samples: with the same measurements held, FITSMC stepped 1 + 2 ms commands exactly what it
// commands stepped 1 + 1 + 1 ms. (Stepped once per call, the operators would lose a sample.)
TEST_CASE("a longer step advances the fractional operators by every period it covers",
          "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  for (const auto kind : {ControllerKind::kFitsmc, ControllerKind::kSmc}) {
    INFO(ControllerName(kind));
    exo::control::Controller<double, 5> every_tick, skipped_tick;
    REQUIRE(every_tick.Configure(kind, chain, {}) == Status::kOk);
    REQUIRE(skipped_tick.Configure(kind, chain, {}) == Status::kOk);
    exo::control::Measurements<double, 5> m;
    m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
    m.cuff_force << 1.0, -0.5, 0.2;
    every_tick.Step(m, 1e-3);
    every_tick.Step(m, 1e-3);
    const auto a = every_tick.Step(m, 1e-3);
    skipped_tick.Step(m, 1e-3);
    const auto b = skipped_tick.Step(m, 2e-3);
    CHECK(a.surface.isApprox(b.surface, 1e-12));
    CHECK(a.torque.isApprox(b.torque, 1e-12));
    CHECK(!a.surface.isApprox(skipped_tick.Step(m, 1e-3).surface, 1e-6));  // time did move on
  }
}

TEST_CASE("NaN or inf in a measurement never produces a NaN torque", "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity()};
  for (const auto kind : exo::control::kAllControllers) {
    exo::control::Controller<double, 5> controller, twin;
    REQUIRE(controller.Configure(kind, chain, {}) == Status::kOk);
    REQUIRE(twin.Configure(kind, chain, {}) == Status::kOk);
    exo::control::Measurements<double, 5> m;
    m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
    m.cuff_force << 1.0, -0.5, 0.2;
    for (int k = 0; k < 50; ++k) {
      controller.Step(m, 1e-3);
      twin.Step(m, 1e-3);
    }
    for (const double bad : bad_values) {
      for (int field = 0; field < 3; ++field) {
        auto corrupted = m;
        (field == 0   ? corrupted.q[2]
         : field == 1 ? corrupted.qd[4]
                      : corrupted.cuff_force[1]) = bad;
        INFO(ControllerName(kind) << " field " << field);
        const auto out = controller.Step(corrupted, 1e-3);
        CHECK(out.status == Status::kNotFinite);
        CHECK(out.torque.allFinite());
        CHECK(out.torque.isZero());
      }
    }
    // The refused samples moved no state: the controller still matches its twin.
    const auto a = controller.Step(m, 1e-3);
    const auto b = twin.Step(m, 1e-3);
    INFO(ControllerName(kind));
    CHECK((a.torque - b.torque).cwiseAbs().maxCoeff() == 0.0);
    CHECK(controller.Step(m, std::numeric_limits<double>::quiet_NaN()).status ==
          Status::kNotFinite);
  }
  exo::control::Controller<double, 5> unconfigured;
  CHECK(unconfigured.Step({}, 1e-3).status == Status::kFailedPrecondition);
}

TEST_CASE("invalid parameters are refused", "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::Controller<double, 5> controller;
  exo::control::ControllerParams<double, 5> p;
  p.sliding.gamma = 2.5;
  CHECK(controller.Configure(ControllerKind::kFitsmc, chain, p) == Status::kInvalidArgument);
  p = {};
  p.sliding.order1 = -2.5;
  CHECK(controller.Configure(ControllerKind::kAfitsmc, chain, p) == Status::kInvalidArgument);
  p = {};
  p.feedforward.torque_limit_nm[2] = 0;
  CHECK(controller.Configure(ControllerKind::kGravity, chain, p) == Status::kInvalidArgument);
  p = {};
  p.passivity.scale_min = 3;
  CHECK(controller.Configure(ControllerKind::kPassivity, chain, p) == Status::kInvalidArgument);
  CHECK_FALSE(controller.configured());
  exo::control::ControllerKind parsed{};
  CHECK(exo::control::ParseControllerName("afitsmc", &parsed));
  CHECK(parsed == ControllerKind::kAfitsmc);
  CHECK_FALSE(exo::control::ParseControllerName("afitsm", &parsed));
  CHECK_FALSE(exo::control::ParseControllerName("afitsmcx", &parsed));
}

TEST_CASE("100 000 control steps allocate nothing", "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  for (const auto kind : exo::control::kAllControllers) {
    exo::control::Controller<double, 5> controller;
    REQUIRE(controller.Configure(kind, chain, {}) == Status::kOk);
    exo::control::Measurements<double, 5> m;
    m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
    double sum = 0;
    exo::test::AllocationScope scope;
    for (int k = 0; k < 100000; ++k) {
      m.cuff_force << std::sin(1e-3 * k), 0.3, -0.2 * std::cos(2e-3 * k);
      m.qd[1] = 0.1 * std::sin(1e-3 * k);
      sum += controller.Step(m, 1e-3).torque.sum();
    }
    const auto allocations = scope.Allocations();  // before INFO, which allocates
    INFO(ControllerName(kind));
    CHECK(allocations == 0);
    CHECK(std::isfinite(sum));
  }
}

TEST_CASE("10 000 fixed-point (Q11.20) control steps allocate nothing",
          "[unit][controllers][fixed]") {
  using Q = exo::Q20;
  const auto chain = exo::model::MakeExoChain<double>().Cast<Q>();
  for (const auto kind : exo::control::kAllControllers) {
    static exo::control::Controller<Q, 5> controller;
    REQUIRE(controller.Configure(kind, chain, {}) == Status::kOk);
    exo::control::Measurements<Q, 5> m;
    m.q << Q(0.4), Q(0.4), Q(-0.1), Q(-0.1), Q(0.1);
    double peak = 0;
    exo::test::AllocationScope scope;
    for (int k = 0; k < 10000; ++k) {
      m.cuff_force << Q(std::sin(1e-3 * k)), Q(0.3), Q(-0.2 * std::cos(2e-3 * k));
      m.qd[1] = Q(0.1 * std::sin(1e-3 * k));
      const auto out = controller.Step(m, Q(1e-3));
      peak = std::max(peak, static_cast<double>(out.torque.cwiseAbs().maxCoeff()));
    }
    const auto allocations = scope.Allocations();
    INFO(ControllerName(kind));
    CHECK(allocations == 0);
    CHECK(peak > 0.0);
    CHECK(peak <= 18.0);
  }
}

TEST_CASE("the float instantiation runs the exoskeleton", "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>().Cast<float>();
  for (const auto kind : exo::control::kAllControllers) {
    exo::control::Controller<float, 5> controller;
    REQUIRE(controller.Configure(kind, chain, {}) == Status::kOk);
    exo::control::Measurements<float, 5> m;
    m.q << 0.4F, 0.4F, -0.1F, -0.1F, 0.1F;
    m.cuff_force << 0.5F, -0.2F, 0.1F;
    for (int k = 0; k < 1000; ++k) {
      const auto out = controller.Step(m, 1e-3F);
      REQUIRE(out.status == Status::kOk);
      REQUIRE(out.torque.allFinite());
    }
  }
}

TEST_CASE("the embedded AFITSMC configuration behaves like the paper's",
          "[unit][controllers][long]") {
  // M = 10 sections and the FIS/adaptation at 250 Hz: what fits the Cortex-M4F budget.
  Params embedded;
  embedded.sliding.sections = 10;
  embedded.sliding.gain_update_divider = 4;
  const auto fast = exo::test::RunOneDof(ControllerKind::kAfitsmc, embedded);
  const auto paper = exo::test::RunOneDof(ControllerKind::kAfitsmc, Params{});
  REQUIRE(fast.finite);
  CHECK(fast.ise < 2.0 * paper.ise);
  CHECK(fast.ise > 0.5 * paper.ise);
  CHECK(fast.peak_force_late < 2.0 * paper.peak_force_late);
}

// With the gains updated every 4 ticks, a step that covers two periods (a skipped tick) must
// count in the adaptation: the gains integrate the time since they last moved, not 4 periods.
TEST_CASE("the adaptation integrates the time since its last update, skipped ticks included",
          "[unit][controllers]") {
  Params p;
  p.sliding.gain_update_divider = 4;
  const auto nominal = exo::test::OneDofChain();
  // 1 N m of interaction error held: the gains grow at a known rate.
  exo::control::Measurements<double, 1> m;
  m.desired_interaction_nm[0] = -1.0;
  const auto final_gain = [&](bool skip_ticks) {
    static exo::control::Controller<double, 1> controller;
    REQUIRE(controller.Configure(ControllerKind::kAfitsmc, nominal, p) == Status::kOk);
    double elapsed_s = 0, gain = 0, first = 0;
    for (int k = 0; elapsed_s < 0.4 - 1e-9; ++k) {
      // Every fourth group's third step covers two periods: 5 ms in 4 steps.
      const double dt_s = skip_ticks && k % 4 == 2 ? 2e-3 : 1e-3;
      const auto out = controller.Step(m, dt_s);
      REQUIRE(out.status == Status::kOk);
      elapsed_s += dt_s;
      gain = out.gain1[0];
      first = k == 0 ? gain : first;
    }
    return gain - first;
  };
  const double steady = final_gain(false);
  const double skipping = final_gain(true);
  INFO("K1 growth over 0.4 s: every tick " << steady << ", with skipped ticks " << skipping);
  REQUIRE(steady > 0.01);
  CHECK(std::abs(skipping - steady) < 0.05 * steady);
}

TEST_CASE("a controller set compiles in only its controllers and refuses the others",
          "[unit][controllers]") {
  using exo::control::ControllerBit;
  using Full = exo::control::Controller<double, 1>;
  using OnlyAfitsmc = exo::control::Controller<double, 1, 21, exo::control::kAllReducers,
                                               ControllerBit(ControllerKind::kAfitsmc)>;
  // The passivity, AFSMC, gravity and admittance controllers' state is left out.
  CHECK(sizeof(OnlyAfitsmc) < sizeof(Full));
  static OnlyAfitsmc controller;
  const auto nominal = exo::test::OneDofChain();
  for (const auto kind : exo::control::kAllControllers) {
    INFO(ControllerName(kind));
    const Status expected =
        kind == ControllerKind::kAfitsmc ? Status::kOk : Status::kInvalidArgument;
    CHECK(controller.Configure(kind, nominal, Params{}) == expected);
  }
  CHECK(controller.kind() == ControllerKind::kAfitsmc);
}

TEST_CASE("the feed-forward's one Newton-Euler pass is kappa M q''^ + C q' + G of the model",
          "[unit][controllers]") {
  const auto chain = exo::model::MakeExoChain<double>();
  exo::control::FeedforwardParams<double, 5> p;
  p.inertia_factor = 0.7;
  exo::control::ModelFeedforward<double, 5> feedforward;
  REQUIRE(feedforward.Configure(chain, p) == Status::kOk);
  exo::control::Measurements<double, 5> m;
  m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
  m.qd << -0.4, 0.6, -1.5, -1.5, 1.0;
  (void)feedforward.Evaluate(m, 1e-3);
  m.q << 0.41, 0.39, -0.12, -0.09, 0.11;
  m.qd << -0.3, 0.5, -1.2, -1.7, 1.4;  // a velocity change: q''^ is not zero
  const auto f = feedforward.Evaluate(m, 1e-3);
  REQUIRE(f.acceleration.cwiseAbs().maxCoeff() > 1.0);
  const auto terms = exo::model::EvaluateModel(chain, m.q, m.qd);
  const Eigen::Matrix<double, 5, 1> expected =
      0.7 * terms.mass * f.acceleration + terms.coriolis + terms.gravity;
  CHECK((f.model_torque - expected).norm() < 1e-12 * expected.norm());
  const Eigen::Matrix<double, 5, 1> still = Eigen::Matrix<double, 5, 1>::Zero();
  CHECK((feedforward.InverseDynamics(still, still) - terms.gravity).norm() <
        1e-12 * terms.gravity.norm());
}
