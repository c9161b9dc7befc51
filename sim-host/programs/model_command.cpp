// SPDX-License-Identifier: MIT
// exo-tool fk / dyn: the nominal exoskeleton model at a given state.
//   fk  --q a,b,c,d,e                 x,y,z of the cuff [m], then the 3 x 5 Jacobian J [m/rad]
//   dyn --q ... --qd ... [--qdd ...]  M (5 rows) [kg m^2], C q', G, tau = M q'' + C q' + G [N m]
// CSV, 17 significant digits; one labelled row per quantity.
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::tool {
namespace {

using Vec5 = model::VectorN<double, model::kExoJoints>;

Vec5 ParseJointVector(const std::string& option, const std::string& text) {
  const auto values = ParseNumberList(option, text);
  if (values.size() != static_cast<std::size_t>(model::kExoJoints)) {
    throw UsageError(option + ": expected " + std::to_string(model::kExoJoints) +
                     " comma-separated values, got " + std::to_string(values.size()));
  }
  Vec5 v;
  for (int i = 0; i < model::kExoJoints; ++i) {
    v[i] = values[i];
  }
  return v;
}

template <typename Row>
void PrintRow(const char* label, const Row& row) {
  std::printf("%s", label);
  for (int i = 0; i < row.size(); ++i) {
    std::printf(",%.17g", row(i));
  }
  std::printf("\n");
}

struct ModelOptions {
  std::string q, qd, qdd;
};

void RunFk(const ModelOptions& options) {
  const Vec5 q = ParseJointVector("--q", options.q);
  const auto chain = model::MakeExoChain<double>();
  const auto kin = model::ComputeKinematics(chain, q);
  const auto jacobian = model::ToolJacobian(kin);
  PrintRow("cuff_m", kin.tool.transpose());
  for (int r = 0; r < 3; ++r) {
    const char* labels[] = {"J_x", "J_y", "J_z"};
    PrintRow(labels[r], jacobian.row(r));
  }
}

void RunDyn(const ModelOptions& options) {
  const Vec5 q = ParseJointVector("--q", options.q);
  const Vec5 qd = ParseJointVector("--qd", options.qd);
  const Vec5 qdd =
      options.qdd.empty() ? Vec5(Vec5::Zero()) : ParseJointVector("--qdd", options.qdd);
  const auto chain = model::MakeExoChain<double>();
  const auto terms = model::EvaluateModel(chain, q, qd);
  for (int r = 0; r < model::kExoJoints; ++r) {
    const std::string label = "M_" + std::to_string(r + 1);
    PrintRow(label.c_str(), terms.mass.row(r));
  }
  PrintRow("Cqd", terms.coriolis.transpose());
  PrintRow("G", terms.gravity.transpose());
  const Vec5 tau = terms.mass * qdd + terms.coriolis + terms.gravity;
  PrintRow("tau", tau.transpose());
}

}  // namespace

void RegisterModelCommands(CLI::App& app) {
  auto fk = std::make_shared<ModelOptions>();
  CLI::App* fk_command =
      app.add_subcommand("fk", "Cuff position [m] and Jacobian [m/rad] of the nominal model");
  fk_command->add_option("--q", fk->q, "Joint angles q1..q5 [rad], comma-separated")->required();
  fk_command->callback([fk] { RunFk(*fk); });

  auto dyn = std::make_shared<ModelOptions>();
  CLI::App* dyn_command =
      app.add_subcommand("dyn", "M, C q', G and tau = M q'' + C q' + G of the nominal model");
  dyn_command->add_option("--q", dyn->q, "Joint angles [rad]")->required();
  dyn_command->add_option("--qd", dyn->qd, "Joint velocities [rad/s]")->required();
  dyn_command->add_option("--qdd", dyn->qdd, "Joint accelerations [rad/s^2] (default 0)");
  dyn_command->callback([dyn] { RunDyn(*dyn); });
}

}  // namespace exo::tool
