// SPDX-License-Identifier: MIT
// exo-plant: the plant behind five MIT-mode actuators and the cuff force sensor, on SocketCAN
// (default vcan0 = motors 1-3, vcan1 = motors 4-5 + sensor). Runs until the firmware has sent
// --ticks SYNCs, until the firmware has taken every actuator out of motor mode (its stop), or until
// the buses are idle for --idle-ms after the first frame.
//   exo-plant --scenario FILE [--bus0 vcan0] [--bus1 vcan1] [--truth FILE] [--candump FILE]
//   [--ticks N]
//             [--fault KEY=VALUE ...]
// SIGINT/SIGTERM end the run with the ground-truth and candump logs flushed and closed.
// Prints the bus-time accounting at the end. Exit 0, 2 on bad usage, 1 if a bus cannot be opened.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "exo/boards/device_file.hpp"
#include "exo/hal/socketcan_bus.hpp"
#include "exo/plant/plant_peer.hpp"
#include "exo/plant/truth_log.hpp"
#include "exo/scenario/scenario.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) {
  g_stop = 1;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exo-plant: the exoskeleton, the arm and the sensor as CAN peers"};
  std::string scenario_path, bus0 = "vcan0", bus1 = "vcan1", truth_path, candump_path;
  long ticks = 0;
  int idle_ms = 2000;
  int substeps = 10;
  app.add_option("--scenario", scenario_path, "Scenario file (TOML)")->required();
  app.add_option("--bus0", bus0, "Interface of bus 0 (motors 1-3)");
  app.add_option("--bus1", bus1, "Interface of bus 1 (motors 4-5, sensor)");
  app.add_option("--truth", truth_path, "Ground-truth log (CSV)");
  app.add_option("--candump", candump_path,
                 "Log every received frame in candump -L format (canplayer replays it)");
  app.add_option("--ticks", ticks, "Stop at the SYNC after this many (0: when the firmware stops)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--idle-ms", idle_ms, "Stop after this long without frames")
      ->check(CLI::Range(10, 600000));
  app.add_option("--substeps", substeps, "RK4 steps per control period")
      ->check(CLI::Range(1, 1000));
  std::vector<std::string> fault_settings;
  app.add_option(
      "--fault", fault_settings,
      "Inject a fault, KEY=VALUE as in a scenario's [faults] table (docs/safety.md); repeatable");
  std::string device_path;
  app.add_option("--device", device_path,
                 "Device description (TOML): the actuators' models and ranges (default: the "
                 "compiled-in device)");
  exo::study::Scenario scenario;
  exo::app::DeviceDescription device;
  try {
    app.parse(argc, argv);
    scenario = exo::study::LoadScenario(scenario_path);
    if (!device_path.empty()) {
      device = exo::boards::LoadDevice(device_path);
    }
    for (const std::string& setting : fault_settings) {
      exo::study::ApplyFaultSetting(setting, &scenario.faults);
    }
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::fprintf(stderr, "exo-plant: %s\n", error.what());
    return 2;
  } catch (const exo::study::ScenarioError& error) {
    std::fprintf(stderr, "exo-plant: %s\n", error.what());
    return 2;
  } catch (const exo::boards::DeviceFileError& error) {
    std::fprintf(stderr, "exo-plant: %s\n", error.what());
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  exo::hal::SocketCanBus buses[2];
  if (buses[0].Open(bus0.c_str()) != exo::Status::kOk ||
      buses[1].Open(bus1.c_str()) != exo::Status::kOk) {
    std::fprintf(
        stderr,
        "exo-plant: cannot open %s and %s (scripts/vcan-up, or run inside scripts/uml-run)\n",
        bus0.c_str(), bus1.c_str());
    return 1;
  }
  const exo::drivers::BusLayout& layout = device.layout;
  constexpr std::uint32_t kPeriodUs = 1000;  // the firmware's control period (exo-fw --rate 1000)
  exo::plant::Plant<5> plant(exo::study::MakePlantParams(scenario));
  plant.Reset(scenario.q0, scenario.qd0);
  exo::plant::PlantPeer peer(
      &plant, layout, kPeriodUs, exo::study::MakeSensorParams(scenario),
      [&](double t) { return scenario.VoluntaryForce(t); }, substeps, scenario.faults);
  peer.AttachBus(0, &buses[0]);
  peer.AttachBus(1, &buses[1]);
  exo::plant::TruthLog truth;
  if (!truth_path.empty() && !truth.Open(truth_path)) {
    std::fprintf(stderr, "exo-plant: cannot write %s\n", truth_path.c_str());
    return 1;
  }
  int worst_bits[2] = {0, 0};
  peer.OnAdvance([&] {
    truth.Write(plant, peer.held_torque());
    for (int b = 0; b < 2; ++b) worst_bits[b] = std::max(worst_bits[b], peer.bits_last_tick(b));
  });

  std::FILE* candump = nullptr;
  if (!candump_path.empty() && (candump = std::fopen(candump_path.c_str(), "w")) == nullptr) {
    std::fprintf(stderr, "exo-plant: cannot write %s\n", candump_path.c_str());
    return 1;
  }
  const std::string names[2] = {bus0, bus1};
  // candump -L: "(seconds.micros) interface ID#DATA", the format canplayer reads.
  auto log_frame = [&](int bus, const exo::hal::CanFrame& f) {
    if (candump == nullptr) return;
    std::fprintf(candump, "(%llu.%06llu) %s %03X#",
                 static_cast<unsigned long long>(f.timestamp_ns / 1000000000ULL),
                 static_cast<unsigned long long>((f.timestamp_ns / 1000ULL) % 1000000ULL),
                 names[bus].c_str(), f.id);
    for (int i = 0; i < f.dlc; ++i) std::fprintf(candump, "%02X", f.data[i]);
    std::fputc('\n', candump);
  };
  std::printf("exo-plant: %s on %s, %s\n", scenario.name.c_str(), bus0.c_str(), bus1.c_str());
  std::fflush(stdout);
  // Frames are handled in the order they were sent, across both buses: one pending frame per
  // bus, the earlier kernel timestamp first (vcan queues a frame to every reader before the
  // sender's write returns, so an earlier frame on the other bus is always already there).
  // Frames are handled in the order they were sent across both buses (kernel timestamps). vcan
  // queues a frame to every reader before the sender's write returns, so reading bus 0, bus 1,
  // then bus 0 again and finding it empty leaves nothing unread that is older than what was read:
  // the merged batch is a consistent prefix of the traffic. One system call per read.
  constexpr int kBatch = 64;
  constexpr int kPollMs = 50;
  static exo::hal::CanFrame batch[2][kBatch];
  bool started = false;
  int idle_waited_ms = 0;
  while (g_stop == 0) {
    if ((ticks > 0 && peer.syncs() > static_cast<std::uint32_t>(ticks)) ||
        peer.all_motors_released()) {
      break;
    }
    // Wait first: after a batch the firmware has yet to answer, so a read now would find nothing.
    pollfd fds[2] = {{buses[0].native_handle(), POLLIN, 0}, {buses[1].native_handle(), POLLIN, 0}};
    if (::poll(fds, 2, kPollMs) <= 0) {
      idle_waited_ms += kPollMs;
      if (started && idle_waited_ms > idle_ms) break;
      if (!started && idle_waited_ms > 60000) break;  // nobody came within a minute
      continue;
    }
    int count[2] = {0, 0};
    for (int read = 0, empty_after_other = 0; read < 8 && empty_after_other == 0; ++read) {
      const int b = read % 2;
      const int got = buses[b].TakeQueued(&batch[b][count[b]], kBatch - count[b]);
      count[b] += got;
      empty_after_other = (read > 0 && got == 0) ? 1 : 0;
    }
    for (int i0 = 0, i1 = 0; i0 < count[0] || i1 < count[1];) {
      const bool take1 = i0 == count[0] ||
                         (i1 < count[1] && batch[1][i1].timestamp_ns < batch[0][i0].timestamp_ns);
      const int b = take1 ? 1 : 0;
      const exo::hal::CanFrame& frame = take1 ? batch[1][i1++] : batch[0][i0++];
      log_frame(b, frame);
      peer.Feed(b, frame);
    }
    started = true;
    idle_waited_ms = 0;
  }
  truth.Close();
  if (candump != nullptr) std::fclose(candump);
  std::printf(
      "exo-plant: %u SYNCs, worst bus load %d / %d bits per tick (budget %u), %u ticks over "
      "budget, "
      "%u unknown frames\n",
      peer.syncs(), worst_bits[0], worst_bits[1], kPeriodUs, peer.ticks_over_budget(),
      peer.unknown_frames());
  if (scenario.faults.any()) {
    std::printf("exo-plant: faults injected from %.3f s: %u frames lost, %u garbage frames\n",
                scenario.faults.start_s, peer.dropped_frames(), peer.injected_frames());
  }
  if (g_stop != 0) return 130;
  return 0;
}
