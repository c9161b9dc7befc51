// SPDX-License-Identifier: MIT
// exo-canping: the raw SocketCAN round trip, the transport's floor under a lockstep tick.
//   exo-canping --echo [--bus vcan0] [--bus1 vcan1] [--idle-ms 2000]
//   exo-canping [--bus vcan0] [--count 2000]              one frame out, one back
//   exo-canping --tick-pattern [--bus vcan0] [--bus1 vcan1] [--count 2000]
// Both sides use the project's SocketCAN backend (the same Send/Receive path as exo-fw and
// exo-plant), so the figures are what that path costs without any control or plant work.
// The tick pattern moves the frames of one control tick of the default layout with none of its
// work: a SYNC on each bus (bus 1 answers it with two sensor frames), then three poll rounds
// (bus 0: three commands, bus 1: two, each answered by one reply; the buses overlap).
// Prints "bench: can round trip = <mean> us" (or "bench: can tick pattern = <mean> us") and the
// p50/p99; exit 0, 1 if a bus cannot be opened or the echo stops answering, 2 on bad usage.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "exo/hal/host_clock.hpp"
#include "exo/hal/socketcan_bus.hpp"

namespace {

constexpr std::uint32_t kPingId = 0x700;  // answered with kPongId on the same bus
constexpr std::uint32_t kPongId = 0x701;
constexpr std::uint32_t kSyncId = 0x702;  // answered with two kSampleId frames on bus 1 only
constexpr std::uint32_t kSampleId = 0x703;

int Echo(exo::hal::SocketCanBus (&buses)[2], int idle_ms) {
  const exo::hal::CanFilter requests{kPingId, 0x7FC, false};  // 0x700, 0x702
  for (exo::hal::SocketCanBus& bus : buses) (void)bus.SetFilters(&requests, 1);
  long answered = 0;
  exo::hal::CanFrame batch[32];
  for (;;) {
    pollfd fds[2] = {{buses[0].native_handle(), POLLIN, 0}, {buses[1].native_handle(), POLLIN, 0}};
    if (::poll(fds, 2, idle_ms) <= 0) {
      break;
    }
    for (int b = 0; b < 2; ++b) {
      const int got = buses[b].TakeQueued(batch, 32);
      for (int i = 0; i < got; ++i) {
        exo::hal::CanFrame answer = batch[i];
        const bool ping = answer.id == kPingId;
        answer.id = ping ? kPongId : kSampleId;
        for (int copies = ping ? 1 : (b == 1 ? 2 : 0); copies > 0; --copies) {
          answered += buses[b].Send(answer) == exo::Status::kOk ? 1 : 0;
        }
      }
    }
  }
  std::printf("exo-canping: echo answered %ld frames\n", answered);
  return 0;
}

// Waits on `bus` for `pongs` replies and `samples` sensor frames; false on a timeout.
bool Await(exo::hal::SocketCanBus* bus, int pongs, int samples, std::uint64_t deadline_us) {
  exo::hal::CanFrame frame;
  for (int guard = 0; guard < 16 && (pongs > 0 || samples > 0); ++guard) {
    if (bus->Receive(&frame, deadline_us) != exo::Status::kOk) {
      return false;
    }
    pongs -= frame.id == kPongId ? 1 : 0;
    samples -= frame.id == kSampleId ? 1 : 0;
  }
  return pongs <= 0 && samples <= 0;
}

void Report(const char* what, std::vector<double>* samples_us) {
  double sum = 0.0;
  for (const double t : *samples_us) sum += t;
  std::sort(samples_us->begin(), samples_us->end());
  const auto at = [&](double p) {
    return (*samples_us)[static_cast<std::size_t>(p * (samples_us->size() - 1))];
  };
  std::printf("bench: can %s = %.1f us\n", what, sum / static_cast<double>(samples_us->size()));
  std::printf("exo-canping: %zu x %s, p50 %.1f us, p99 %.1f us, max %.1f us\n", samples_us->size(),
              what, at(0.5), at(0.99), samples_us->back());
}

int TickPattern(exo::hal::SocketCanBus (&buses)[2], int count) {
  const exo::hal::CanFilter answers{kPongId, 0x7FD, false};  // 0x701, 0x703
  for (exo::hal::SocketCanBus& bus : buses) (void)bus.SetFilters(&answers, 1);
  std::vector<double> tick_us;
  tick_us.reserve(static_cast<std::size_t>(count));
  exo::hal::CanFrame sync, ping;
  sync.id = kSyncId;
  sync.dlc = 1;
  ping.id = kPingId;
  ping.dlc = 8;
  constexpr int kWarmup = 50;
  for (int k = -kWarmup; k < count; ++k) {
    const std::uint64_t start_us = exo::hal::MonotonicMicros();
    const std::uint64_t deadline_us = start_us + 1000000U;
    bool ok = buses[0].Send(sync) == exo::Status::kOk && buses[1].Send(sync) == exo::Status::kOk;
    for (int round = 0; round < 3 && ok; ++round) {
      const bool bus1_polled = round < 2;
      ok = buses[0].Send(ping) == exo::Status::kOk &&
           (!bus1_polled || buses[1].Send(ping) == exo::Status::kOk) &&
           Await(&buses[0], 1, 0, deadline_us) &&
           (!bus1_polled || Await(&buses[1], 1, round == 0 ? 2 : 0, deadline_us));
    }
    if (!ok) {
      std::fprintf(stderr, "exo-canping: no echo in tick %d (is exo-canping --echo running?)\n", k);
      return 1;
    }
    if (k >= 0) {
      tick_us.push_back(static_cast<double>(exo::hal::MonotonicMicros() - start_us));
    }
  }
  Report("tick pattern", &tick_us);
  return 0;
}

int Ping(exo::hal::SocketCanBus* bus, int count) {
  const exo::hal::CanFilter pong{kPongId, exo::hal::kStandardIdMask, false};
  (void)bus->SetFilters(&pong, 1);
  std::vector<double> round_trip_us;
  round_trip_us.reserve(static_cast<std::size_t>(count));
  exo::hal::CanFrame frame;
  frame.id = kPingId;
  frame.dlc = 8;
  constexpr int kWarmup = 50;  // first frames pay for page faults and scheduler wake-ups
  for (int k = -kWarmup; k < count; ++k) {
    frame.data[0] = static_cast<std::uint8_t>(k);
    const std::uint64_t sent_us = exo::hal::MonotonicMicros();
    exo::hal::CanFrame reply;
    if (bus->Send(frame) != exo::Status::kOk ||
        bus->Receive(&reply, sent_us + 1000000U) != exo::Status::kOk ||
        reply.data[0] != frame.data[0]) {
      std::fprintf(stderr, "exo-canping: no echo for frame %d (is exo-canping --echo running?)\n",
                   k);
      return 1;
    }
    if (k >= 0) {
      round_trip_us.push_back(static_cast<double>(exo::hal::MonotonicMicros() - sent_us));
    }
  }
  Report("round trip", &round_trip_us);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-canping: raw SocketCAN round trip (one frame each way)"};
  std::string bus_name = "vcan0", bus1_name = "vcan1";
  bool echo = false, tick_pattern = false;
  int count = 2000;
  int idle_ms = 2000;
  app.add_option("--bus", bus_name, "CAN interface");
  app.add_option("--bus1", bus1_name, "Second CAN interface (echo and tick pattern)");
  app.add_flag("--echo", echo, "Answer pings instead of sending them");
  app.add_flag("--tick-pattern", tick_pattern,
               "Time the frame pattern of one control tick over both buses");
  app.add_option("--count", count, "Round trips to time")->check(CLI::Range(1, 10000000));
  app.add_option("--idle-ms", idle_ms, "Echo: stop after this long without a ping")
      ->check(CLI::Range(10, 600000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "exo-canping: %s\n", error.what());
    return 2;
  }
  static exo::hal::SocketCanBus buses[2];
  const bool two_buses = echo || tick_pattern;
  if (buses[0].Open(bus_name.c_str()) != exo::Status::kOk ||
      (two_buses && buses[1].Open(bus1_name.c_str()) != exo::Status::kOk)) {
    std::fprintf(
        stderr,
        "exo-canping: cannot open %s%s%s (scripts/vcan-up, or run inside scripts/uml-run)\n",
        bus_name.c_str(), two_buses ? " and " : "", two_buses ? bus1_name.c_str() : "");
    return 1;
  }
  if (echo) return Echo(buses, idle_ms);
  return tick_pattern ? TickPattern(buses, count) : Ping(&buses[0], count);
}
