// SPDX-License-Identifier: MIT
#include "reference_data.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#ifndef EXO_TEST_DATA_DIR
#error "EXO_TEST_DATA_DIR must point at tests/data"
#endif

namespace exo::test {
namespace {

std::vector<std::string> ReadLines(const std::string& relative) {
  std::ifstream in(DataPath(relative));
  if (!in) {
    throw std::runtime_error("cannot open reference file " + DataPath(relative));
  }
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

void Require(bool condition, const std::string& what) {
  if (!condition) {
    throw std::runtime_error("reference data: " + what);
  }
}

// Index of the first line at or after `from` containing `marker`.
std::size_t Find(const std::vector<std::string>& lines, const std::string& marker,
                 std::size_t from = 0) {
  for (std::size_t i = from; i < lines.size(); ++i) {
    if (Contains(lines[i], marker)) {
      return i;
    }
  }
  throw std::runtime_error("reference data: marker not found: " + marker);
}

std::string OrderText(double order) {
  char text[16];
  std::snprintf(text, sizeof text, "%+.1f", order);
  return text;
}

}  // namespace

std::string DataPath(const std::string& relative) {
  return std::string(EXO_TEST_DATA_DIR) + "/" + relative;
}

OustaloupTable LoadOustaloupTable(double order) {
  const auto lines = ReadLines("reference/oustaloup_tables.out");
  char header[32];
  std::snprintf(header, sizeof header, "r=%.1f  K=", order);
  std::size_t i = Find(lines, header);
  OustaloupTable table;
  Require(std::sscanf(lines[i].c_str() + lines[i].find("K=wh^r=") + 7, "%lf", &table.gain) == 1,
          "gain");
  i += 2;  // column header
  for (; i < lines.size(); ++i) {
    OustaloupTableRow row{};
    if (std::sscanf(lines[i].c_str(), "%d %lf %lf %lf %lf %lf", &row.k, &row.zero, &row.pole,
                    &row.b0, &row.b1, &row.a1) != 6) {
      break;
    }
    table.rows.push_back(row);
  }
  i = Find(lines, "y[1]=", i);
  std::istringstream samples(lines[i]);
  for (std::string item; samples >> item;) {
    int n = 0;
    double y = 0;
    if (std::sscanf(item.c_str(), "y[%d]=%lf", &n, &y) == 2) {
      table.step[n] = y;
    }
  }
  Require(table.rows.size() == 21 && table.step.size() == 7, "oustaloup table shape");
  return table;
}

std::vector<FrequencyRow> LoadFrequencyResponse(double order, int sections) {
  const auto lines = ReadLines("reference/oustaloup_ref.out");
  char header[64];
  // The file writes the order with its sign: "r=-0.5", "r=+0.5".
  std::snprintf(header, sizeof header, "Frequency response r=%s, M=%d sections",
                OrderText(order).c_str(), sections);
  std::size_t i = Find(lines, header) + 2;
  std::vector<FrequencyRow> rows;
  for (; i < lines.size(); ++i) {
    FrequencyRow row{};
    if (std::sscanf(lines[i].c_str(), " %lf %lf %lf | %lf %lf", &row.w, &row.ideal_db,
                    &row.ideal_deg, &row.approx_db, &row.approx_deg) != 5) {
      break;
    }
    rows.push_back(row);
  }
  Require(rows.size() == 9, "frequency response shape");
  return rows;
}

std::vector<StepRow> LoadContinuousStep(const std::string& label) {
  const auto lines = ReadLines("reference/oustaloup_ref.out");
  std::size_t i = Find(lines, "=== D.");
  i = label == "D^-0.8" ? Find(lines, "D^-0.8 (M=21)", i) : Find(lines, "  " + label, i);
  std::vector<StepRow> rows;
  for (++i; i < lines.size(); ++i) {
    StepRow row{};
    if (std::sscanf(lines[i].c_str(), " t= %lf exact %lf approx %lf rel.err %lf", &row.t,
                    &row.exact, &row.approx, &row.relative_error_percent) != 4) {
      break;
    }
    rows.push_back(row);
  }
  Require(rows.size() >= 5, "continuous step shape");
  return rows;
}

std::vector<DiscreteRow> LoadDiscreteResponse(double sample_time_s) {
  const auto lines = ReadLines("reference/oustaloup_ref.out");
  char header[32];
  std::snprintf(header, sizeof header, "T=%g s:", sample_time_s);
  std::size_t i = Find(lines, header, Find(lines, "=== E.")) + 2;
  std::vector<DiscreteRow> rows;
  for (; i < lines.size(); ++i) {
    DiscreteRow row{};
    if (std::sscanf(lines[i].c_str(), " %lf %lf %lf | %lf %lf | %lf %lf", &row.w, &row.cont_db,
                    &row.cont_deg, &row.tustin_db, &row.tustin_deg, &row.mpz_db,
                    &row.mpz_deg) != 7) {
      break;
    }
    rows.push_back(row);
  }
  Require(rows.size() == 7, "discrete response shape");
  return rows;
}

std::vector<PrecisionRow> LoadPrecisionStep1k() {
  const auto lines = ReadLines("reference/prec_1k_step.out");
  std::vector<PrecisionRow> rows;
  for (const auto& line : lines) {
    PrecisionRow row{};
    if (std::sscanf(line.c_str(), " %lf %lf %lf |", &row.t, &row.exact, &row.double_df1) == 3) {
      rows.push_back(row);
    }
  }
  Require(rows.size() == 6, "precision table shape");
  return rows;
}

std::vector<RippleRow> LoadRipple() {
  const auto lines = ReadLines("reference/ripple.out");
  std::vector<RippleRow> rows;
  for (const auto& line : lines) {
    RippleRow row{};
    if (std::sscanf(line.c_str(),
                    "r=%lf M=%d : max err in [0.1,10] rad/s: %lf dB %lf deg ; in [0.01,100]: %lf "
                    "dB %lf deg",
                    &row.order, &row.sections, &row.narrow_db, &row.narrow_deg, &row.wide_db,
                    &row.wide_deg) == 6) {
      rows.push_back(row);
    }
  }
  Require(rows.size() == 20, "ripple table shape");
  return rows;
}

std::vector<CentroidRow> LoadMendelCentroids() {
  const auto lines = ReadLines("reference/it2_typereduction_ref.out");
  std::vector<CentroidRow> rows;
  for (std::size_t i = Find(lines, "Test vector 1"); i < lines.size(); ++i) {
    CentroidRow row{};
    if (std::sscanf(lines[i].c_str(), " [%lf,%lf] %lf %lf |", &row.m1, &row.m2, &row.c_l,
                    &row.c_r) == 4) {
      rows.push_back(row);
    }
  }
  Require(rows.size() == 9, "TV-1 shape");
  return rows;
}

namespace {
std::vector<double> ParseBracketList(const std::string& line) {
  std::vector<double> values;
  const std::size_t open = line.find('[');
  const std::size_t close = line.find(']');
  Require(open != std::string::npos && close != std::string::npos, "list in: " + line);
  std::stringstream stream(line.substr(open + 1, close - open - 1));
  for (std::string item; std::getline(stream, item, ',');) {
    values.push_back(std::stod(item));
  }
  return values;
}
double NumberAfter(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(key);
  Require(at != std::string::npos, "key '" + key + "' in: " + line);
  return std::stod(line.substr(at + key.size()));
}
}  // namespace

CosCase LoadFiveRuleCase() {
  const auto lines = ReadLines("reference/it2_typereduction_ref.out");
  const std::size_t start = Find(lines, "Test vector 2");
  CosCase c;
  c.yl = ParseBracketList(lines[Find(lines, "yl_i =", start)]);
  c.yr = ParseBracketList(lines[Find(lines, "yr_i =", start)]);
  c.lower = ParseBracketList(lines[Find(lines, "f_lo =", start)]);
  c.upper = ParseBracketList(lines[Find(lines, "f_hi =", start)]);
  const std::string& exhaustive = lines[Find(lines, "exhaustive :", start)];
  c.exact_yl = NumberAfter(exhaustive, "yl = ");
  c.exact_yr = NumberAfter(exhaustive, "yr = ");
  c.exact_y = NumberAfter(exhaustive, "(yl+yr)/2 = ");
  c.nie_tan = NumberAfter(lines[Find(lines, "Nie-Tan", start)], "y = ");
  c.bmm = NumberAfter(lines[Find(lines, "BMM m=n=.5", start)], "y = ");
  const std::string& wm = lines[Find(lines, "Wu-Mendel", start)];
  Require(std::sscanf(wm.c_str() + wm.find("yl in"), "yl in [%lf, %lf], yr in [%lf, %lf], y ~ %lf",
                      &c.wm_yl_min, &c.wm_yl_max, &c.wm_yr_min, &c.wm_yr_max, &c.wm_y) == 5,
          "Wu-Mendel line");
  Require(c.yl.size() == 5 && c.yr.size() == 5 && c.lower.size() == 5 && c.upper.size() == 5,
          "TV-2 shape");
  return c;
}

}  // namespace exo::test
