// SPDX-License-Identifier: MIT
// exo-fw: the host board of the firmware. The same ControlLoop as the MCU image, with SocketCAN
// buses and the host's monotonic clock; this file is the composition root.
//   exo-fw [--controller afitsmc] [--bus0 vcan0] [--bus1 vcan1] [--rate 1000]
//          [--mode lockstep|realtime] [--duration 10]
// lockstep: the next tick starts as soon as the last one is done (plant time = SYNC count x dt);
//           every reply is waited for (--reply-timeout-us, default 1 s) and one missing is a fault,
//           so a lockstep run gives the same bytes on any host, however slow or loaded.
// realtime: SYNC paced by an absolute-deadline timer; period jitter and deadline misses reported.
// SIGINT/SIGTERM end the run with zero torque and the exit frame sent to every actuator first.
// In fault the safe stop repeats every tick; after --fault-linger-ticks of it the run ends.
// SIGUSR1 is the explicit recovery command of the supervisor (docs/safety.md): honoured in fault
// once a tick was healthy. Exit status: 0, 130 on a signal, 3 if the run ended in fault, 2 on bad
// usage, 1 if a bus cannot be opened.
// This is the host board only: its command line and statistics use the C++ library (CLI11,
// std::string, std::vector); nothing in this file is part of an MCU image, and the control loop
// it drives is the heap-free one.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <memory>
#include <vector>

#include "exo/app/control_loop_instances.hpp"
#include "exo/boards/device_file.hpp"
#include "exo/hal/host_clock.hpp"
#include "exo/hal/socketcan_bus.hpp"
#include "exo/model/exo_model.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_recover = 0;
void OnSignal(int) {
  g_stop = 1;
}
void OnRecover(int) {
  g_recover = 1;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-fw: the exo-zf firmware on the host, over SocketCAN"};
  std::string controller_name = "afitsmc", bus0 = "vcan0", bus1 = "vcan1", mode = "lockstep";
  int rate_hz = 1000;
  int reply_timeout_us = 0;
  double duration_s = 10.0;
  int max_overruns = -1;
  long fault_linger_ticks = 50;
  app.add_option("--controller", controller_name,
                 "smc|fitsmc|afitsmc|passivity|afsmc|gravity|admittance");
  app.add_option("--bus0", bus0, "Interface of bus 0 (motors 1-3)");
  app.add_option("--bus1", bus1, "Interface of bus 1 (motors 4-5, sensor)");
  app.add_option("--rate", rate_hz, "Control rate [Hz]")->check(CLI::Range(10, 4000));
  app.add_option("--mode", mode, "lockstep or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration", duration_s, "Run length [s]")->check(CLI::Range(0.001, 3600.0));
  app.add_option(
         "--reply-timeout-us", reply_timeout_us,
         "Deadline of each poll round (default: 1 s in lockstep, half a period in realtime)")
      ->check(CLI::Range(50, 10000000));
  app.add_option("--max-overruns", max_overruns,
                 "Consecutive overrun ticks before a fault (default: 3 in realtime, not checked in "
                 "lockstep; 0: off)")
      ->check(CLI::Range(0, 1000000));
  std::string device_path;
  app.add_option("--device", device_path,
                 "Device description (TOML; default: the compiled-in device, "
                 "firmware/boards/host/device.toml)");
  app.add_option(
         "--fault-linger-ticks", fault_linger_ticks,
         "After a fault: ticks of safe torque off before the run ends (0: run to --duration)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "exo-fw: %s\n", error.what());
    return 2;
  }
  exo::control::ControllerKind kind{};
  if (!exo::control::ParseControllerName(controller_name.c_str(), &kind)) {
    std::fprintf(stderr, "exo-fw: --controller: unknown controller '%s'\n",
                 controller_name.c_str());
    return 2;
  }
  exo::app::DeviceDescription device;
  if (!device_path.empty()) {
    try {
      device = exo::boards::LoadDevice(device_path);
    } catch (const exo::boards::DeviceFileError& error) {
      std::fprintf(stderr, "exo-fw: %s\n", error.what());
      return 2;
    }
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGUSR1, OnRecover);

  static exo::hal::SocketCanBus buses[2];
  static exo::hal::HostClock clock;
  if (buses[0].Open(bus0.c_str()) != exo::Status::kOk ||
      buses[1].Open(bus1.c_str()) != exo::Status::kOk) {
    std::fprintf(stderr,
                 "exo-fw: cannot open %s and %s (scripts/vcan-up, or run inside scripts/uml-run)\n",
                 bus0.c_str(), bus1.c_str());
    return 1;
  }
  // Only what the firmware listens to: replies, the sensor's data, nothing else.
  for (int b = 0; b < 2; ++b) {
    exo::hal::CanFilter filters[exo::drivers::BusLayout::kMaxReceiveFilters];
    (void)buses[b].SetFilters(filters, device.layout.ReceiveFilters(b, filters));
  }

  exo::app::LoopConfig config;
  config.device = device;
  config.period_us = static_cast<std::uint32_t>(1000000 / rate_hz);
  // Lockstep is about determinism: a slow peer is waited for. Real time is about deadlines.
  config.reply_timeout_us = static_cast<std::uint32_t>(
      reply_timeout_us > 0 ? reply_timeout_us
                           : (mode == "lockstep" ? 1000000 : 1000000 / rate_hz / 2));
  // A lockstep tick waits for a slow peer by design: its duration is not an overrun.
  config.device.limits.overrun_ticks =
      max_overruns >= 0 ? max_overruns : (mode == "lockstep" ? 0 : 3);
  if (mode == "lockstep") {
    // Every reply is waited for, up to the reply timeout: one that still has not come is a dead
    // peer, not a tick to ride through. A tick that rode through would make the run's output
    // depend on how fast the host is (docs/protocol.md, "Lockstep").
    config.device.limits.reply_misses = 1;
    config.device.limits.sensor_misses = 1;
  }
  static auto loop = std::make_unique<exo::app::ControlLoop<double>>(
      std::array<exo::hal::CanBus*, 2>{&buses[0], &buses[1]}, &clock);
  if (loop->Configure(config, kind, exo::model::MakeExoChain<double>(), {}) != exo::Status::kOk) {
    std::fprintf(stderr, "exo-fw: configuration refused\n");
    return 2;
  }
  loop->Start();
  const auto ticks = static_cast<long>(duration_s * rate_hz + 0.5);
  const bool realtime = mode == "realtime";
  std::vector<double> jitter_us;
  jitter_us.reserve(static_cast<std::size_t>(ticks));
  long incomplete = 0, misses = 0;
  const std::uint64_t start = clock.NowMicros();
  const std::uint64_t first_deadline = start + config.period_us;
  long k = 0;
  long skipped = 0;
  bool fault_reported = false;
  long last_complete = -1;
  long fault_since = 0;
  for (long slot = 0; slot < ticks && g_stop == 0; ++slot, ++k) {
    if (realtime) {
      const std::uint64_t deadline =
          first_deadline + static_cast<std::uint64_t>(slot) * config.period_us;
      // Behind by more than a period: those slots are lost (counted), as on a real overrun.
      const std::uint64_t now = clock.NowMicros();
      if (now > deadline + config.period_us) {
        const long behind = static_cast<long>((now - deadline) / config.period_us);
        skipped += behind;
        slot += behind;
        if (slot >= ticks) break;
        continue;
      }
      clock.SleepUntil(deadline);
      jitter_us.push_back(static_cast<double>(clock.NowMicros() - deadline));
    }
    const std::uint64_t tick_start = realtime ? clock.NowMicros() : 0;
    if (g_recover != 0) {
      g_recover = 0;
      std::printf("exo-fw: recovery %s at tick %ld\n",
                  loop->RequestRecovery() ? "accepted" : "refused", k);
    }
    const exo::app::TickReport report = loop->Tick();
    if (report.state == exo::app::SupervisorState::kFault && !fault_reported) {
      fault_reported = true;
      std::printf(
          "exo-fw: fault at tick %ld: %s%s%s; safe torque off (zero torque, exit frames), "
          "%ld tick(s) after the last complete tick\n",
          k, exo::app::FaultCauseName(report.cause), report.fault_joint >= 0 ? ", joint " : "",
          report.fault_joint >= 0 ? std::to_string(report.fault_joint + 1).c_str() : "",
          k - last_complete);
      std::fflush(stdout);
      fault_since = k;
    } else if (report.state != exo::app::SupervisorState::kFault) {
      fault_reported = false;
    }
    if (fault_reported && fault_linger_ticks > 0 && k - fault_since >= fault_linger_ticks) {
      break;  // the safe stop has been repeated long enough; Stop() sends it once more
    }
    incomplete += report.replies_complete ? 0 : 1;
    last_complete = report.replies_complete && report.state == exo::app::SupervisorState::kRun
                        ? k
                        : last_complete;
    misses += (realtime && clock.NowMicros() - tick_start > config.period_us) ? 1 : 0;
  }
  if (!loop->Stop()) {
    std::fprintf(stderr, "exo-fw: the stop's frames did not all leave (a bus is off or full)\n");
  }
  const double elapsed_s = static_cast<double>(clock.NowMicros() - start) * 1e-6;
  std::printf("exo-fw: %s %s %ld ticks in %.3f s (%.2fx real time), %ld incomplete\n",
              controller_name.c_str(), mode.c_str(), k, elapsed_s,
              (k / static_cast<double>(rate_hz)) / elapsed_s, incomplete);
  std::printf("exo-fw: %d round trips per tick, %.1f us per tick\n", loop->RoundTripsPerTick(),
              k > 0 ? elapsed_s * 1e6 / static_cast<double>(k) : 0.0);
  if (realtime) {
    std::printf(
        "exo-fw: period jitter p50 %.1f us, p99 %.1f us, max %.1f us; deadline misses %ld, "
        "periods skipped %ld\n",
        Percentile(jitter_us, 0.5), Percentile(jitter_us, 0.99),
        jitter_us.empty() ? 0.0 : *std::max_element(jitter_us.begin(), jitter_us.end()), misses,
        skipped);
  }
  const exo::app::Supervisor& supervisor = loop->supervisor();
  std::printf("exo-fw: supervisor %s%s%s\n", exo::app::SupervisorStateName(supervisor.state()),
              supervisor.state() == exo::app::SupervisorState::kFault ? ": " : "",
              supervisor.state() == exo::app::SupervisorState::kFault
                  ? exo::app::FaultCauseName(supervisor.cause())
                  : "");
  if (g_stop != 0) return 130;
  return supervisor.state() == exo::app::SupervisorState::kFault ? 3 : 0;
}
