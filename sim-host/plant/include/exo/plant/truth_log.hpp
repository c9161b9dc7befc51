// SPDX-License-Identifier: MIT
// The plant's ground-truth log: one CSV row per physics advance, full precision, so that two runs
// (in process, or over vcan) can be compared byte for byte.
//   t, q1..q5 [rad], qd1..qd5 [rad/s], tau1..tau5 [N m] (held over the last period),
//   e1..e5 = J^T f_c [N m], fc_x, fc_y, fc_z [N] (base frame)
#pragma once

#include <cstdio>
#include <string>

#include "exo/plant/plant.hpp"

namespace exo::plant {

class TruthLog {
 public:
  TruthLog() = default;
  TruthLog(const TruthLog&) = delete;
  TruthLog& operator=(const TruthLog&) = delete;
  ~TruthLog() { Close(); }

  bool Open(const std::string& path) {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) {
      return false;
    }
    std::fputs("t", file_);
    for (const char* name : {"q", "qd", "tau", "e"}) {
      for (int j = 1; j <= 5; ++j) std::fprintf(file_, ",%s%d", name, j);
    }
    std::fputs(",fc_x,fc_y,fc_z\n", file_);
    return true;
  }

  void Write(const Plant<5>& plant, const Vec<5>& held_torque) {
    if (file_ == nullptr) {
      return;
    }
    std::fprintf(file_, "%.17g", plant.time_s());
    auto row = [this](const auto& v) {
      for (int i = 0; i < v.size(); ++i) std::fprintf(file_, ",%.17g", v[i]);
    };
    row(plant.state().q);
    row(plant.state().qd);
    row(held_torque);
    row(plant.InteractionTorque());
    row(plant.CuffForce());
    std::fputc('\n', file_);
  }

  void Close() {
    if (file_ != nullptr) {
      std::fclose(file_);
      file_ = nullptr;
    }
  }

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace exo::plant
