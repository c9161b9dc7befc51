// SPDX-License-Identifier: MIT
// exo-tool oustaloup: design a fractional operator and print its sections or its response.
//   --coeffs                      k,zero,pole,b0,b1,a1 (rad/s; y = b0 x + b1 x1 - a1 y1)
//   --input step|sine:F --samples N   n,y for a unit step or a unit sine of F Hz from n = 1
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "exo/control/oustaloup.hpp"

namespace exo::tool {
namespace {

constexpr int kCapacity = 64;

struct OustaloupOptions {
  double order = 0;
  int sections = 0;
  std::vector<double> band;
  double sample_time_s = 0;
  std::string discretization = "tustin";
  std::string scalar = "double";
  bool coefficients = false;
  std::string input;
  long samples = 0;
};

control::OustaloupSpec ToSpec(const OustaloupOptions& options) {
  control::OustaloupSpec spec;
  spec.order = options.order;
  spec.sections = options.sections;
  spec.band_low_rad_s = options.band[0];
  spec.band_high_rad_s = options.band[1];
  spec.sample_time_s = options.sample_time_s;
  spec.discretization = options.discretization == "mpz" ? control::Discretization::kMatchedPoleZero
                                                        : control::Discretization::kTustin;
  const control::OustaloupCheck check = control::CheckOustaloupSpec(spec, kCapacity);
  if (check != control::OustaloupCheck::kOk) {
    throw UsageError(std::string("invalid filter: ") + control::OustaloupCheckMessage(check));
  }
  return spec;
}

void PrintCoefficients(const control::OustaloupSpec& spec) {
  control::OustaloupDesign<kCapacity> design;
  (void)control::DesignOustaloup(spec, &design);  // validated by ToSpec
  std::printf("k,zero,pole,b0,b1,a1\n");
  for (int k = 0; k < design.sections; ++k) {
    const auto c = control::DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                              spec.sample_time_s, spec.discretization);
    std::printf("%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", k + 1, design.zeros_rad_s[k],
                design.poles_rad_s[k], c.b0, c.b1, c.a1);
  }
}

template <typename Scalar>
void PrintResponse(const control::OustaloupSpec& spec, bool sine, double frequency_hz,
                   long samples) {
  control::FractionalOperator<Scalar, kCapacity> op;
  (void)op.Configure(spec);  // validated by ToSpec
  std::printf("n,y\n");
  for (long n = 1; n <= samples; ++n) {
    const double t = static_cast<double>(n - 1) * spec.sample_time_s;
    const double x = sine ? std::sin(2.0 * control::kPi * frequency_hz * t) : 1.0;
    const Scalar y = op.Step(static_cast<Scalar>(x));
    std::printf("%ld,%.17g\n", n, static_cast<double>(y));
  }
}

void Run(const OustaloupOptions& options) {
  const control::OustaloupSpec spec = ToSpec(options);
  if (options.coefficients == !options.input.empty()) {
    throw UsageError("give either --coeffs or --input (with --samples)");
  }
  if (options.coefficients) {
    PrintCoefficients(spec);
    return;
  }
  bool sine = false;
  double frequency_hz = 0;
  if (options.input.rfind("sine:", 0) == 0) {
    sine = true;
    frequency_hz = ParseNumberList("--input sine:FREQ_HZ", options.input.substr(5)).at(0);
    if (frequency_hz <= 0) {
      throw UsageError("--input sine:FREQ_HZ needs a positive frequency");
    }
  } else if (options.input != "step") {
    throw UsageError("--input must be step or sine:FREQ_HZ, got '" + options.input + "'");
  }
  if (options.samples < 1) {
    throw UsageError("--input needs --samples N with N >= 1");
  }
  if (options.scalar == "float") {
    PrintResponse<float>(spec, sine, frequency_hz, options.samples);
  } else {
    PrintResponse<double>(spec, sine, frequency_hz, options.samples);
  }
}

}  // namespace

void RegisterOustaloupCommand(CLI::App& app) {
  auto options = std::make_shared<OustaloupOptions>();
  CLI::App* command = app.add_subcommand(
      "oustaloup",
      "Design an Oustaloup fractional operator s^r and print its sections or response");
  command->add_option("--order", options->order, "Fractional order r in (-2, 2); r < 0 integrates")
      ->required();
  command
      ->add_option("--sections", options->sections,
                   "Number M of first-order sections (FOMCON's N gives M = 2N + 1)")
      ->required();
  command->add_option("--band", options->band, "Band WB WH in rad/s")->expected(2)->required();
  command->add_option("--ts", options->sample_time_s, "Sample time in s")->required();
  command->add_option("--discretization", options->discretization, "Per-section rule")
      ->check(CLI::IsMember({"tustin", "mpz"}));
  command->add_option("--scalar", options->scalar, "Arithmetic of the realisation (--input only)")
      ->check(CLI::IsMember({"double", "float"}));
  command->add_flag("--coeffs", options->coefficients, "Print the section table as CSV");
  command->add_option("--input", options->input, "step or sine:FREQ_HZ (unit amplitude)");
  command->add_option("--samples", options->samples, "Number of samples for --input");
  command->callback([options] { Run(*options); });
}

}  // namespace exo::tool
