// SPDX-License-Identifier: MIT
// exo-tool it2-tr: centre-of-sets type reduction of a rule base given on the command line.
// Prints one CSV line "yl,yr,y" with 17 significant digits.
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "exo/control/it2_type_reduction.hpp"

namespace exo::tool {
namespace {

constexpr int kCapacity = 250;

struct It2Options {
  std::string method;
  std::string yl, yr, lower, upper;
};

control::TypeReducer ParseMethod(const std::string& name) {
  using control::TypeReducer;
  for (const TypeReducer reducer :
       {TypeReducer::kPaper, TypeReducer::kPaperWeighted, TypeReducer::kKarnikMendel,
        TypeReducer::kEnhancedKarnikMendel, TypeReducer::kEiasc, TypeReducer::kNieTan,
        TypeReducer::kBegianMelekMendel, TypeReducer::kWuMendel}) {
    if (name == control::TypeReducerName(reducer)) {
      return reducer;
    }
  }
  throw UsageError("--method: unknown reducer '" + name + "'");
}

void Run(const It2Options& options) {
  const control::TypeReducer method = ParseMethod(options.method);
  const auto yl = ParseNumberList("--yl", options.yl);
  const auto yr = ParseNumberList("--yr", options.yr);
  const auto lower = ParseNumberList("--flo", options.lower);
  const auto upper = ParseNumberList("--fhi", options.upper);
  const std::size_t n = yl.size();
  if (yr.size() != n || lower.size() != n || upper.size() != n) {
    throw UsageError("--yl, --yr, --flo and --fhi must have the same length (got " +
                     std::to_string(yl.size()) + ", " + std::to_string(yr.size()) + ", " +
                     std::to_string(lower.size()) + ", " + std::to_string(upper.size()) + ")");
  }
  if (n > static_cast<std::size_t>(kCapacity)) {
    throw UsageError("at most " + std::to_string(kCapacity) + " rules");
  }
  control::CentreOfSets<double, kCapacity>::Firing flo{}, fhi{};
  for (std::size_t i = 0; i < n; ++i) {
    const std::string rule = "rule " + std::to_string(i + 1);
    if (lower[i] < 0 || upper[i] < 0) {
      throw UsageError(rule + ": firing strengths must not be negative");
    }
    if (lower[i] > upper[i]) {
      throw UsageError(rule + ": inverted firing interval (flo > fhi)");
    }
    if (upper[i] > 1) {
      throw UsageError(rule + ": firing strengths must not exceed 1");
    }
    if (yl[i] > yr[i]) {
      throw UsageError(rule + ": inverted consequent (yl > yr)");
    }
    flo[i] = lower[i];
    fhi[i] = upper[i];
  }
  control::CentreOfSets<double, kCapacity> rules;
  if (rules.Configure(yl.data(), yr.data(), static_cast<int>(n)) != Status::kOk) {
    throw UsageError("rule base refused");
  }
  const auto r = rules.Reduce(method, flo, fhi);
  if (r.fallback) {
    std::fprintf(stderr, "exo-tool: note: %s\n",
                 method == control::TypeReducer::kWuMendel
                     ? "no lower firing: Wu-Mendel bounds undefined, exact EIASC interval printed"
                     : "no rule fires: fallback output (mean of consequent midpoints)");
  }
  std::printf("%.17g,%.17g,%.17g\n", r.y_l, r.y_r, r.y);
}

}  // namespace

void RegisterIt2Command(CLI::App& app) {
  auto options = std::make_shared<It2Options>();
  CLI::App* command = app.add_subcommand(
      "it2-tr", "Centre-of-sets type reduction; prints yl,yr,y (NT and BMM: y three times)");
  command->add_option("--method", options->method, "paper|km|ekm|eiasc|nt|bmm|wm")->required();
  command->add_option("--yl", options->yl, "Left consequent ends, comma-separated")->required();
  command->add_option("--yr", options->yr, "Right consequent ends")->required();
  command->add_option("--flo", options->lower, "Lower firing strengths in [0, 1]")->required();
  command->add_option("--fhi", options->upper, "Upper firing strengths in [0, 1]")->required();
  command->callback([options] { Run(*options); });
}

}  // namespace exo::tool
