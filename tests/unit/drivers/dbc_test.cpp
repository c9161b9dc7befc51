// SPDX-License-Identifier: MIT
// The shipped DBC files (drivers/dbc) against the codecs: frames encoded by the codecs are decoded
// with the DBC's start bits, lengths, byte order, factors and offsets (a DBC reader written here,
// independent of the codecs), and raw signal values packed by the DBC are decoded by the codecs.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include "exo/drivers/mit_motor.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"

namespace {

struct Signal {
  int start = 0, length = 0;
  bool big_endian = true, is_signed = false;
  double factor = 1, offset = 0;
};
using Message = std::map<std::string, Signal>;

std::map<std::uint32_t, Message> LoadDbc(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::map<std::uint32_t, Message> dbc;
  std::uint32_t current = 0;
  for (std::string line; std::getline(in, line);) {
    unsigned id = 0;
    char name[64] = {};
    int start = 0, length = 0, order = 0;
    char sign = '+';
    double factor = 0, offset = 0;
    if (std::sscanf(line.c_str(), "BO_ %u %63[^:]:", &id, name) == 2) {
      current = id;
      dbc[current];
    } else if (std::sscanf(line.c_str(), " SG_ %63s : %d|%d@%1d%c (%lf,%lf)", name, &start, &length,
                           &order, &sign, &factor, &offset) == 7) {
      Signal s;
      s.start = start;
      s.length = length;
      s.big_endian = order == 0;
      s.is_signed = sign == '-';
      s.factor = factor;
      s.offset = offset;
      dbc[current][name] = s;
    }
  }
  return dbc;
}

// Motorola (big-endian) DBC numbering: the start bit is the signal's MSB; walking towards the
// LSB goes down a byte's bits and then to bit 7 of the next byte.
std::uint64_t Raw(const exo::hal::CanFrame& f, const Signal& s) {
  REQUIRE(s.big_endian);
  int byte = s.start / 8, bit = s.start % 8;
  std::uint64_t value = 0;
  for (int i = 0; i < s.length; ++i) {
    value = (value << 1) | ((f.data[byte] >> bit) & 1U);
    if (bit == 0) {
      ++byte;
      bit = 7;
    } else {
      --bit;
    }
  }
  return value;
}
void Pack(exo::hal::CanFrame* f, const Signal& s, std::uint64_t raw) {
  int byte = s.start / 8, bit = s.start % 8;
  for (int i = s.length - 1; i >= 0; --i) {
    const std::uint8_t mask = static_cast<std::uint8_t>(1U << bit);
    f->data[byte] = static_cast<std::uint8_t>(((raw >> i) & 1U) ? (f->data[byte] | mask)
                                                                : (f->data[byte] & ~mask));
    if (bit == 0) {
      ++byte;
      bit = 7;
    } else {
      --bit;
    }
  }
}
double Physical(const exo::hal::CanFrame& f, const Signal& s) {
  const std::uint64_t raw = Raw(f, s);
  double value = static_cast<double>(raw);
  if (s.is_signed && (raw >> (s.length - 1)) != 0) {
    value -= std::ldexp(1.0, s.length);
  }
  return value * s.factor + s.offset;
}

}  // namespace

TEST_CASE("DBC of bus 0: MIT commands and replies decode like the codecs", "[unit][can][dbc]") {
  const auto dbc = LoadDbc(EXO_DBC_DIR "/exo_zf_bus0.dbc");
  REQUIRE(dbc.count(1));
  REQUIRE(dbc.count(0));
  REQUIRE(dbc.count(0x80));
  std::mt19937 random(3);
  std::uniform_real_distribution<float> p(-12.5F, 12.5F), v(-50, 50), kp(0, 500), kd(0, 5),
      t(-18, 18);
  for (int k = 0; k < 2000; ++k) {
    const exo::drivers::MitCommand c{p(random), v(random), kp(random), kd(random), t(random)};
    const auto frame = exo::drivers::EncodeMitCommand(1 + k % 3, c, exo::drivers::kAk80_9);
    exo::drivers::MitCommand decoded;
    REQUIRE(exo::drivers::DecodeMitCommand(frame, exo::drivers::kAk80_9, &decoded) ==
            exo::Status::kOk);
    const Message& m = dbc.at(frame.id);
    REQUIRE(Physical(frame, m.at("position")) == Approx(decoded.position_rad).margin(1e-5));
    REQUIRE(Physical(frame, m.at("velocity")) == Approx(decoded.velocity_rad_s).margin(1e-4));
    REQUIRE(Physical(frame, m.at("kp")) == Approx(decoded.kp).margin(1e-3));
    REQUIRE(Physical(frame, m.at("kd")) == Approx(decoded.kd).margin(1e-5));
    REQUIRE(Physical(frame, m.at("torque")) == Approx(decoded.torque_nm).margin(1e-4));

    // The other way: raw values packed by the DBC layout decode to the same fields.
    exo::hal::CanFrame packed;
    packed.id = frame.id;
    packed.dlc = 8;
    for (const char* name : {"position", "velocity", "kp", "kd", "torque"}) {
      Pack(&packed, m.at(name), Raw(frame, m.at(name)));
    }
    REQUIRE(packed.data == frame.data);

    const exo::drivers::MitReply r{
        static_cast<std::uint8_t>(1 + k % 3), p(random), v(random), t(random), 7, 1};
    const auto reply = exo::drivers::EncodeMitReply(r, exo::drivers::kAk80_9, 8);
    exo::drivers::MitReply back;
    REQUIRE(exo::drivers::DecodeMitReply(reply, exo::drivers::kAk80_9, &back) == exo::Status::kOk);
    const Message& rm = dbc.at(0);
    REQUIRE(Physical(reply, rm.at("motor_id")) == back.motor_id);
    REQUIRE(Physical(reply, rm.at("position")) == Approx(back.position_rad).margin(1e-5));
    REQUIRE(Physical(reply, rm.at("velocity")) == Approx(back.velocity_rad_s).margin(1e-4));
    REQUIRE(Physical(reply, rm.at("torque")) == Approx(back.torque_nm).margin(1e-4));
    REQUIRE(Physical(reply, rm.at("byte6")) == 7);
    REQUIRE(Physical(reply, rm.at("error")) == 1);
  }
  const auto sync = exo::drivers::EncodeSync(201);
  CHECK(Physical(sync, dbc.at(0x80).at("counter")) == 201);
}

TEST_CASE("DBC of bus 1: the AK60-6 range and the sensor frames", "[unit][can][dbc]") {
  const auto dbc = LoadDbc(EXO_DBC_DIR "/exo_zf_bus1.dbc");
  exo::drivers::MitCommand c;
  c.torque_nm = 7.3F;
  const auto frame = exo::drivers::EncodeMitCommand(5, c, exo::drivers::kAk60_6);
  exo::drivers::MitCommand decoded;
  REQUIRE(exo::drivers::DecodeMitCommand(frame, exo::drivers::kAk60_6, &decoded) ==
          exo::Status::kOk);
  CHECK(Physical(frame, dbc.at(5).at("torque")) == Approx(decoded.torque_nm).margin(1e-4));
  std::mt19937 random(5);
  std::uniform_int_distribution<int> counts(-32768, 32767);
  for (int k = 0; k < 2000; ++k) {
    exo::drivers::RftCounts s;
    for (int i = 0; i < 3; ++i) {
      s.force[i] = static_cast<std::int16_t>(counts(random));
      s.torque[i] = static_cast<std::int16_t>(counts(random));
    }
    s.overload = static_cast<std::uint8_t>(k & 1);
    const auto halves = exo::drivers::EncodeRftSample(s);
    const Message& a = dbc.at(1);
    const Message& b = dbc.at(2);
    REQUIRE(Physical(halves[0], a.at("echo")) == 0x0B);
    REQUIRE(Physical(halves[0], a.at("fx")) == Approx(s.force[0] / 50.0).margin(1e-9));
    REQUIRE(Physical(halves[0], a.at("fy")) == Approx(s.force[1] / 50.0).margin(1e-9));
    REQUIRE(Physical(halves[0], a.at("fz")) == Approx(s.force[2] / 50.0).margin(1e-9));
    const auto tx = static_cast<std::int16_t>((Raw(halves[0], a.at("tx_high")) << 8) |
                                              Raw(halves[1], b.at("tx_low")));
    REQUIRE(tx == s.torque[0]);
    REQUIRE(Physical(halves[1], b.at("ty")) == Approx(s.torque[1] / 2000.0).margin(1e-9));
    REQUIRE(Physical(halves[1], b.at("tz")) == Approx(s.torque[2] / 2000.0).margin(1e-9));
    REQUIRE(Physical(halves[1], b.at("overload")) == s.overload);
  }
  CHECK(Physical(exo::drivers::EncodeRftCommand(exo::drivers::kRftSetBias),
                 dbc.at(0x64).at("command")) == 0x11);
}
