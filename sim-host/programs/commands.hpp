// SPDX-License-Identifier: MIT
// exo-tool subcommands. Each Register* adds one subcommand whose callback does the work; a bad
// argument or value is reported by throwing UsageError, which main() turns into a message on
// stderr and exit status 2.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::tool {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void RegisterOustaloupCommand(CLI::App& app);
void RegisterIt2Command(CLI::App& app);
void RegisterModelCommands(CLI::App& app);

// Parses "a,b,c" into numbers; throws UsageError naming the option on anything that is not a
// finite number.
std::vector<double> ParseNumberList(const std::string& option, const std::string& text);

}  // namespace exo::tool
