// SPDX-License-Identifier: MIT
#include "compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "exo/drivers/sync_frame.hpp"

namespace exo::study {
namespace {

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& error) {
    throw std::runtime_error(path + ": " + error.what());
  }
}

// "080#": how a SYNC frame starts in a candump line.
std::string SyncPrefix() {
  char id[8];
  std::snprintf(id, sizeof id, "%03X#", static_cast<unsigned>(drivers::kSyncId));
  return id;
}

struct LoggedFrame {
  long line = 0;
  std::string text;  // "ID#DATA"
};

// Frames per interface, until each interface's (ticks + 1)-th SYNC (excluded).
std::map<std::string, std::vector<LoggedFrame>> ReadFrames(const std::string& path, long ticks) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::map<std::string, std::vector<LoggedFrame>> frames;
  std::map<std::string, long> syncs;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    const std::size_t first = line.find(' ');
    const std::size_t second = first == std::string::npos ? first : line.find(' ', first + 1);
    if (second == std::string::npos) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not a candump -L line");
    }
    const std::string interface = line.substr(first + 1, second - first - 1);
    const std::string text = line.substr(second + 1);
    if (text.rfind(SyncPrefix(), 0) == 0 && ++syncs[interface] > ticks) continue;
    if (syncs[interface] > ticks) continue;
    frames[interface].push_back({number, text});
  }
  return frames;
}

// The 12-bit torque field of an MIT command "III#16 hex digits" (bytes 6-7, low 12 bits), or -1.
int TorqueField(const std::string& text) {
  const std::size_t hash = text.find('#');
  if (hash == std::string::npos || text.size() != hash + 17) return -1;
  const std::string id = text.substr(0, hash);
  const long can_id = std::strtol(id.c_str(), nullptr, 16);
  if (can_id < 1 || can_id > 0x7F) return -1;
  return static_cast<int>(std::strtol(text.substr(hash + 14, 3).c_str(), nullptr, 16));
}

}  // namespace

std::vector<MetricDifference> CompareMetrics(const std::string& a_path, const std::string& b_path,
                                             const std::vector<std::string>& keys) {
  const nlohmann::json a = ReadJson(a_path), b = ReadJson(b_path);
  std::vector<MetricDifference> out;
  for (const std::string& key : keys) {
    const auto require = [&key](const nlohmann::json& json, const std::string& path) {
      if (!json.contains(key) || !json[key].is_number()) {
        throw std::runtime_error(path + ": no number '" + key + "'");
      }
    };
    require(a, a_path);
    require(b, b_path);
    MetricDifference d;
    d.key = key;
    d.a = a[key].get<double>();
    d.b = b[key].get<double>();
    d.relative = d.a == d.b ? 0.0 : std::fabs(d.a - d.b) / std::fabs(d.b);
    out.push_back(d);
  }
  return out;
}

FrameComparison CompareFrames(const std::string& a_path, const std::string& b_path, long ticks) {
  const auto a = ReadFrames(a_path, ticks), b = ReadFrames(b_path, ticks);
  FrameComparison result;
  const auto note = [&](const std::string& text) {
    if (result.first_differences.size() < 20) result.first_differences.push_back(text);
  };
  for (const auto& [interface, a_frames] : a) {
    const auto found = b.find(interface);
    const std::vector<LoggedFrame> empty;
    const std::vector<LoggedFrame>& b_frames = found == b.end() ? empty : found->second;
    long tick = -1;
    const std::size_t n = std::max(a_frames.size(), b_frames.size());
    for (std::size_t i = 0; i < n; ++i) {
      ++result.frames;
      if (i >= a_frames.size() || i >= b_frames.size()) {
        ++result.other;
        note(interface + ": frame " + std::to_string(i) + " only in " +
             (i >= a_frames.size() ? b_path : a_path));
        continue;
      }
      const std::string& x = a_frames[i].text;
      const std::string& y = b_frames[i].text;
      if (x.rfind(SyncPrefix(), 0) == 0) ++tick;
      if (x == y) {
        ++result.equal;
        continue;
      }
      const int tx = TorqueField(x), ty = TorqueField(y);
      const std::string where = interface + " tick " + std::to_string(tick) + ": " + x + " (" +
                                a_path + ":" + std::to_string(a_frames[i].line) + ") vs " + y +
                                " (" + b_path + ":" + std::to_string(b_frames[i].line) + ")";
      if (tx >= 0 && ty >= 0 && x.substr(0, x.size() - 3) == y.substr(0, y.size() - 3)) {
        // Only the last three hex digits, the torque field, differ.
        ++result.torque_only;
        result.max_torque_lsb = std::max(result.max_torque_lsb, std::abs(tx - ty));
        note(where + ", torque field " + std::to_string(tx - ty) + " LSB");
      } else {
        ++result.other;
        note(where);
      }
    }
  }
  for (const auto& [interface, frames] : b) {
    if (a.count(interface) == 0) {
      result.frames += static_cast<long>(frames.size());
      result.other += static_cast<long>(frames.size());
      note(interface + ": only in " + b_path);
    }
  }
  return result;
}

}  // namespace exo::study
