// SPDX-License-Identifier: MIT
// exo-tool: inspect the firmware's kernels by hand. Exit status 0 on success, 2 on bad usage.
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>

#include "commands.hpp"

namespace exo::tool {

std::vector<double> ParseNumberList(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      throw UsageError(option + ": '" + item + "' is not a number");
    }
    if (used != item.size() || !std::isfinite(value)) {
      throw UsageError(option + ": '" + item + "' is not a finite number");
    }
    values.push_back(value);
  }
  if (values.empty() || (!text.empty() && text.back() == ',')) {
    throw UsageError(option + ": expected a comma-separated list of numbers, got '" + text + "'");
  }
  return values;
}

}  // namespace exo::tool

int main(int argc, char** argv) {
  CLI::App app{"exo-tool: inspect the exo-zf control kernels"};
  app.require_subcommand(1);
  exo::tool::RegisterOustaloupCommand(app);
  exo::tool::RegisterIt2Command(app);
  exo::tool::RegisterModelCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::CallForAllHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "exo-tool: %s\nRun with --help for usage.\n", error.what());
    return 2;
  } catch (const exo::tool::UsageError& error) {
    std::fprintf(stderr, "exo-tool: %s\n", error.what());
    return 2;
  }
  return 0;
}
