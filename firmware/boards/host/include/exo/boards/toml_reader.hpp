// SPDX-License-Identifier: MIT
// A strict reader of TOML files for the host's configuration files (scenarios, the device
// description): every error names the source, the line and the key, and is thrown as `Error`
// (constructed from that message). Unknown keys are errors, integers must be written as integers.
#pragma once

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>

namespace exo::boards {

// The whole text of a configuration file; Error("PATH: cannot open WHAT") if it cannot be read.
template <typename Error>
std::string ReadTextFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) {
    throw Error(path + ": cannot open " + what);
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

template <typename Error>
class TomlReader {
 public:
  explicit TomlReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const toml::source_region& where, const std::string& message) const {
    throw Error(source_ + ":" + std::to_string(where.begin.line) + ": " + message);
  }

  // Every key of `table` must be in `allowed`.
  void OnlyKeys(const toml::table& table, const std::set<std::string>& allowed,
                const std::string& context) const {
    for (auto&& [key, value] : table) {
      if (allowed.count(std::string(key.str())) == 0) {
        Fail(key.source(), "unknown key '" + context + std::string(key.str()) + "'");
      }
    }
  }

  const toml::node& Required(const toml::table& table, const std::string& key,
                             const std::string& context) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) {
      Fail(table.source(), "missing required key '" + context + key + "'");
    }
    return *node;
  }

  double Number(const toml::node& node, const std::string& key) const {
    if (auto v = node.value<double>()) {
      if (!std::isfinite(*v)) {
        Fail(node.source(), "'" + key + "' must be a finite number");
      }
      return *v;
    }
    Fail(node.source(), "'" + key + "' must be a number");
  }

  double Positive(const toml::node& node, const std::string& key) const {
    const double v = Number(node, key);
    if (!(v > 0)) {
      Fail(node.source(), "'" + key + "' must be positive");
    }
    return v;
  }

  double NonNegative(const toml::node& node, const std::string& key) const {
    const double v = Number(node, key);
    if (!(v >= 0)) {
      Fail(node.source(), "'" + key + "' must not be negative");
    }
    return v;
  }

  // An integer node's value; nullopt for anything else. toml++'s value<int64_t>() would also take
  // a float node and cast it unchecked, which is undefined for a value like 1e100 (a fuzz finding).
  static std::optional<std::int64_t> Integer(const toml::node& node) {
    if (const toml::value<std::int64_t>* integer = node.as_integer()) return integer->get();
    return std::nullopt;
  }

  const toml::table& Table(const toml::node& node, const std::string& key) const {
    const toml::table* table = node.as_table();
    if (table == nullptr) {
      Fail(node.source(), "'" + key + "' must be a table");
    }
    return *table;
  }

  const toml::array& Array(const toml::node& node, const std::string& key) const {
    const toml::array* array = node.as_array();
    if (array == nullptr) {
      Fail(node.source(), "'" + key + "' must be an array");
    }
    return *array;
  }

  std::string String(const toml::node& node, const std::string& key) const {
    if (auto v = node.value<std::string>()) {
      return *v;
    }
    Fail(node.source(), "'" + key + "' must be a string");
  }

 private:
  std::string source_;
};

}  // namespace exo::boards
