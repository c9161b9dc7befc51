// SPDX-License-Identifier: MIT
// The host end of the serial CAN transport over a unix socket, against a client socket that
// plays the board's UART: lines split anywhere arrive as frames in order, a malformed line is
// counted and the next one still decodes, the filters apply, sent frames arrive as SLCAN lines,
// and the peer hanging up is seen.
#include "exo/hal/slcan_socket_bus.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <string>

using exo::Status;
using exo::hal::CanFrame;
using exo::hal::SlcanSocketBus;

namespace {

struct Pair {
  std::string path = "/tmp/exo-slcan-test-" + std::to_string(::getpid());
  SlcanSocketBus bus;
  int client = -1;
  Pair() {
    REQUIRE(bus.Listen(path.c_str()) == Status::kOk);
    client = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    REQUIRE(::connect(client, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
    REQUIRE(bus.Accept(1000) == Status::kOk);
  }
  ~Pair() {
    if (client >= 0) ::close(client);
  }
  void Write(const std::string& text) const {
    REQUIRE(::write(client, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  }
  // Reads until `n` frames have arrived (or 1 s).
  std::vector<CanFrame> Take(int n) {
    std::vector<CanFrame> frames;
    CanFrame f;
    for (int spin = 0; spin < 1000 && static_cast<int>(frames.size()) < n; ++spin) {
      while (bus.TakeQueued(&f, 1) == 1) frames.push_back(f);
      if (static_cast<int>(frames.size()) < n) ::usleep(1000);
    }
    return frames;
  }
};

}  // namespace

TEST_CASE("slcan socket: lines split anywhere arrive as frames, in order", "[slcan][socket]") {
  Pair p;
  p.Write("t0018");
  p.Write("0102030405060708\rt0");
  p.Write("801FF\r");
  const auto frames = p.Take(2);
  REQUIRE(frames.size() == 2);
  CHECK(frames[0].id == 0x001);
  CHECK(frames[0].dlc == 8);
  CHECK(frames[0].data[7] == 0x08);
  CHECK(frames[1].id == 0x080);
  CHECK(frames[1].dlc == 1);
  CHECK(frames[1].data[0] == 0xFF);
  CHECK(frames[0].timestamp_ns > 0);
  CHECK(frames[1].timestamp_ns >= frames[0].timestamp_ns);
  CHECK(p.bus.counters().rx_frames == 2);
}

TEST_CASE("slcan socket: a malformed line is counted and the next one decodes", "[slcan][socket]") {
  Pair p;
  p.Write("t0019zz\rt0021AB\r");
  const auto frames = p.Take(1);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].id == 0x002);
  CHECK(p.bus.malformed_lines() == 1);
  CHECK(p.bus.counters().rx_malformed == 1);
}

TEST_CASE("slcan socket: the filters apply", "[slcan][socket]") {
  Pair p;
  const exo::hal::CanFilter only_0x080{0x080, 0x7FF, false};
  REQUIRE(p.bus.SetFilters(&only_0x080, 1) == Status::kOk);
  p.Write("t0010\rt0800\r");
  const auto frames = p.Take(1);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].id == 0x080);
  CHECK(p.bus.counters().rx_filtered == 1);
}

TEST_CASE("slcan socket: a sent frame arrives as its SLCAN line; Receive honours its deadline",
          "[slcan][socket]") {
  Pair p;
  CanFrame f;
  f.id = 0x004;
  f.dlc = 2;
  f.data[0] = 0xAB;
  f.data[1] = 0x01;
  REQUIRE(p.bus.Send(f) == Status::kOk);
  char line[32] = {};
  const ssize_t n = ::read(p.client, line, sizeof line - 1);
  CHECK(std::string(line, static_cast<std::size_t>(n)) == "t0042AB01\r");
  CanFrame got;
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const std::uint64_t now_us = static_cast<std::uint64_t>(now.tv_sec) * 1000000U +
                               static_cast<std::uint64_t>(now.tv_nsec) / 1000U;
  CHECK(p.bus.Receive(&got, now_us + 20000) == Status::kTimeout);
  p.Write("t0050\r");
  CHECK(p.bus.Receive(&got, now_us + 1000000) == Status::kOk);
  CHECK(got.id == 0x005);
}

TEST_CASE("slcan socket: the peer hanging up is seen, and sends are refused", "[slcan][socket]") {
  Pair p;
  ::close(p.client);
  p.client = -1;
  CanFrame f;
  for (int spin = 0; spin < 100 && !p.bus.peer_closed(); ++spin) {
    (void)p.bus.TakeQueued(&f, 1);
    ::usleep(1000);
  }
  CHECK(p.bus.peer_closed());
  f.id = 0x001;
  CHECK(p.bus.Send(f) == Status::kUnavailable);
}
