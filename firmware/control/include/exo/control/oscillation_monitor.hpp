// SPDX-License-Identifier: MIT
// The wearable law's oscillation monitor, per joint: how strongly the sliding variable s
// oscillates above a corner below the exoskeleton-cuff mode (docs/control.md, "The wearable law,
// re-derived", item 10). s goes through a second-order Butterworth high-pass (bilinear, designed
// for a joint's own sampling period), and the level is a first-order average of its magnitude. A 3
// Hz start of motion reaches the level at a tenth of its size; the cuff mode's 16-25 Hz at over
// nine tenths. The joints take their samples in turn, one a loop period: each is sampled every N
// periods (5 ms for five joints at 1 kHz, 200 Hz against the 14-25 Hz it watches), so a step costs
// one joint's filter instead of N (docs/performance.md). Nothing filters s before it is sampled:
// the level of white noise is the same, but content near multiples of 200 Hz folds to low
// frequencies, where the high-pass ignores it. Heap-free and bounded: five scalars a joint, a
// handful of multiplies a sample.
#pragma once

#include <array>
#include <cmath>

#include "exo/control/controller_types.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

struct OscillationMonitorSpec {
  double corner_hz = 10;         // the high-pass's corner [Hz]
  double time_constant_s = 0.1;  // the level's averaging [s]
  double sample_time_s = 1e-3;   // the loop's period [s]; a joint is sampled every `joints` of them

  // A corner below a fifth of a joint's sampling rate (the bilinear map's warp stays small and the
  // coefficients far inside Q11.20's range), an average over at least one sample.
  bool Valid(int joints) const {
    const double joint_sample_time_s = sample_time_s * joints;
    return joints > 0 && sample_time_s > 0 && corner_hz > 0 &&
           corner_hz * joint_sample_time_s < 0.2 && time_constant_s >= joint_sample_time_s;
  }
};

template <typename Scalar, int N>
class OscillationMonitor {
 public:
  // The coefficients in double, then rounded once to Scalar. Refuses an invalid spec.
  bool Configure(const OscillationMonitorSpec& spec) {
    if (!spec.Valid(N)) {
      return false;
    }
    const double joint_sample_time_s = spec.sample_time_s * N;
    const double k = std::tan(3.14159265358979323846 * spec.corner_hz * joint_sample_time_s);
    const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
    b0_ = Scalar(norm);  // b2 = b0, b1 = -2 b0
    minus_a1_ = Scalar(-2.0 * (k * k - 1.0) * norm);
    minus_a2_ = Scalar(-(1.0 - std::sqrt(2.0) * k + k * k) * norm);
    averaging_ = Scalar(joint_sample_time_s / spec.time_constant_s);
    Reset();
    return true;
  }

  void Reset() {
    next_joint_ = 0;
    largest_joint_ = 0;
    largest_level_nm_ = Scalar(0);
    primed_.fill(false);
    x1_.setZero();
    x2_.setZero();
    y1_.setZero();
    y2_.setZero();
    level_nm_.setZero();
  }

  // The samples of a step that covers `periods` loop periods (>= 1) of the joints' s [N m]: each
  // period gives the next joint in turn one sample of s as this step holds it (zero-order hold, as
  // the operators have after skipped ticks), from where the last step left off.
  void SampleInTurn(const JointVector<Scalar, N>& s_nm, int periods) {
    for (int r = 0; r < periods; ++r) {
      (void)Update(next_joint_, s_nm[next_joint_]);
      next_joint_ = next_joint_ + 1 < N ? next_joint_ + 1 : 0;
    }
  }
  int next_joint() const { return next_joint_; }

  // One sample of joint i's s [N m], out of turn; returns its level [N m]. The first sample after a
  // reset is taken as held since forever: a loop that engages with s already away from zero has no
  // step to report. Direct form I with the zeros' second difference of s taken first: exact in
  // Q11.20, so a held s gives exactly zero (a transposed form leaves the coefficients' rounding
  // times the poles' DC gain of about 260).
  Scalar Update(int i, Scalar s_nm) {
    if (!primed_[i]) {  // s held at this value since forever
      primed_[i] = true;
      x1_[i] = s_nm;
      x2_[i] = s_nm;
    }
    const Scalar second_difference = s_nm - x1_[i] - x1_[i] + x2_[i];
    const Scalar high_passed =
        MulAdd(b0_, second_difference, MulAdd(minus_a1_, y1_[i], minus_a2_ * y2_[i]));
    x2_[i] = x1_[i];
    x1_[i] = s_nm;
    y2_[i] = y1_[i];
    y1_[i] = high_passed;
    Scalar level_nm = MulAdd(averaging_, Abs(high_passed) - level_nm_[i], level_nm_[i]);
    if (!IsFinite(level_nm)) {  // a non-finite s: the joint starts again at its next sample
      primed_[i] = false;
      y1_[i] = y2_[i] = level_nm = Scalar(0);
    }
    level_nm_[i] = level_nm;
    // The largest level, kept as it changes: a scan only when the largest joint's level falls.
    if (level_nm >= largest_level_nm_) {
      largest_level_nm_ = level_nm;
      largest_joint_ = i;
    } else if (i == largest_joint_) {
      largest_level_nm_ = level_nm_[0];
      largest_joint_ = 0;
      for (int j = 1; j < N; ++j) {
        if (level_nm_[j] > largest_level_nm_) {
          largest_level_nm_ = level_nm_[j];
          largest_joint_ = j;
        }
      }
    }
    return level_nm;
  }

  Scalar level_nm(int i) const { return level_nm_[i]; }
  Scalar largest_level_nm() const { return largest_level_nm_; }  // over the joints [N m]

 private:
  Scalar b0_{0}, minus_a1_{0}, minus_a2_{0};
  Scalar averaging_{0};  // a joint's sample time / time constant [1]
  int next_joint_ = 0;   // whose turn the next loop period is
  int largest_joint_ = 0;
  Scalar largest_level_nm_{0};
  std::array<bool, N> primed_{};
  JointVector<Scalar, N> x1_ = JointVector<Scalar, N>::Zero();  // s one and two samples ago
  JointVector<Scalar, N> x2_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> y1_ = JointVector<Scalar, N>::Zero();  // the high-pass's last outputs
  JointVector<Scalar, N> y2_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> level_nm_ = JointVector<Scalar, N>::Zero();
};

}  // namespace exo::control
