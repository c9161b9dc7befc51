// SPDX-License-Identifier: MIT
// exo-plant: the plant behind five MIT-mode actuators and the cuff force sensor, on SocketCAN
// (default vcan0 = motors 1-3, vcan1 = motors 4-5 + sensor) or on the serial CAN transport
// (--slcan0/--slcan1: SLCAN over unix sockets, which QEMU connects a board image's UARTs to;
// scripts/fil). Runs until the firmware has sent --ticks SYNCs, until the firmware has taken every
// actuator out of motor mode (its stop), until a serial peer hangs up, or until the buses are idle
// for --idle-ms after the first frame.
//   exo-plant --scenario FILE [--bus0 vcan0] [--bus1 vcan1] [--slcan0 SOCKET --slcan1 SOCKET]
//             [--truth FILE] [--candump FILE] [--out DIR [--controller NAME] [--csv-every N]]
//             [--ticks N] [--fault KEY=VALUE ...]
// --out writes what exo-study run writes (timeseries.csv, metrics.json, plots) from the plant's
// side: the truth at the start of every tick, the torques the actuators held.
// SIGINT/SIGTERM end the run with the ground-truth and candump logs flushed and closed.
// Prints the bus-time accounting at the end. Exit 0, 2 on bad usage, 1 if a bus cannot be opened.
#include <poll.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "closed_loop.hpp"
#include "exo/boards/device_file.hpp"
#include "exo/hal/slcan_socket_bus.hpp"
#include "exo/hal/socketcan_bus.hpp"
#include "exo/plant/candump.hpp"
#include "exo/plant/plant_peer.hpp"
#include "exo/plant/truth_log.hpp"
#include "exo/scenario/scenario.hpp"
#include "report.hpp"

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
  std::string ready_path;
  app.add_option("--ready-file", ready_path,
                 "Create this file once the buses are open and the plant is listening (scripts "
                 "wait for it instead of guessing how long a slow host takes to start a process)");
  app.add_option("--substeps", substeps, "RK4 steps per control period")
      ->check(CLI::Range(1, 1000));
  std::vector<std::string> fault_settings;
  app.add_option(
      "--fault", fault_settings,
      "Inject a fault, KEY=VALUE as in a scenario's [faults] table (docs/safety.md); repeatable");
  std::string slcan0, slcan1, out_dir, controller_name = "afitsmc";
  int csv_every = 1;
  int accept_ms = 60000;
  app.add_option("--slcan0", slcan0,
                 "Serve bus 0 as SLCAN on this unix socket (a board image's UART0 in QEMU) "
                 "instead of SocketCAN");
  app.add_option("--slcan1", slcan1, "Serve bus 1 as SLCAN on this unix socket (UART1)");
  app.add_option("--accept-ms", accept_ms, "With --slcan0/1: how long to wait for the peer")
      ->check(CLI::Range(10, 600000));
  app.add_option("--out", out_dir,
                 "Write timeseries.csv, metrics.json and plots here, as exo-study run does");
  app.add_option("--controller", controller_name, "The firmware's controller, for metrics.json");
  app.add_option("--csv-every", csv_every, "With --out: write every Nth tick to timeseries.csv")
      ->check(CLI::Range(1, 1000000));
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
    if (slcan0.empty() != slcan1.empty()) {
      throw CLI::ValidationError("--slcan0/--slcan1", "give both buses' sockets, or neither");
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

  const bool serial = !slcan0.empty();
  static exo::hal::SocketCanBus can_buses[2];
  static exo::hal::SlcanSocketBus serial_buses[2];
  if (serial) {
    if (serial_buses[0].Listen(slcan0.c_str()) != exo::Status::kOk ||
        serial_buses[1].Listen(slcan1.c_str()) != exo::Status::kOk) {
      std::fprintf(stderr, "exo-plant: cannot listen on %s and %s\n", slcan0.c_str(),
                   slcan1.c_str());
      return 1;
    }
    std::printf("exo-plant: listening on %s, %s\n", slcan0.c_str(), slcan1.c_str());
    std::fflush(stdout);
    for (auto& bus : serial_buses) {
      if (bus.Accept(accept_ms) != exo::Status::kOk) {
        std::fprintf(stderr, "exo-plant: nobody connected within %d ms\n", accept_ms);
        return 1;
      }
    }
  } else if (can_buses[0].Open(bus0.c_str()) != exo::Status::kOk ||
             can_buses[1].Open(bus1.c_str()) != exo::Status::kOk) {
    std::fprintf(
        stderr,
        "exo-plant: cannot open %s and %s (scripts/vcan-up, or run inside scripts/uml-run)\n",
        bus0.c_str(), bus1.c_str());
    return 1;
  }
  exo::hal::CanBus* buses[2] = {serial ? static_cast<exo::hal::CanBus*>(&serial_buses[0])
                                       : static_cast<exo::hal::CanBus*>(&can_buses[0]),
                                serial ? static_cast<exo::hal::CanBus*>(&serial_buses[1])
                                       : static_cast<exo::hal::CanBus*>(&can_buses[1])};
  const auto take_queued = [&](int b, exo::hal::CanFrame* out, int capacity) {
    return serial ? serial_buses[b].TakeQueued(out, capacity)
                  : can_buses[b].TakeQueued(out, capacity);
  };
  const auto handle = [&](int b) {
    return serial ? serial_buses[b].native_handle() : can_buses[b].native_handle();
  };
  const exo::drivers::BusLayout& layout = device.layout;
  constexpr std::uint32_t kPeriodUs = 1000;  // the firmware's control period (exo-fw --rate 1000)
  exo::plant::Plant<5> plant(exo::study::MakePlantParams(scenario));
  plant.Reset(scenario.q0, scenario.qd0);
  exo::plant::PlantPeer peer(
      &plant, layout, kPeriodUs, exo::study::MakeSensorParams(scenario),
      [&](double t) { return scenario.VoluntaryForce(t); }, substeps, scenario.faults);
  peer.AttachBus(0, buses[0]);
  peer.AttachBus(1, buses[1]);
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
  // The run's metrics from the plant's side, sampled as the in-process loop samples them.
  const double dt_s = kPeriodUs * 1e-6;
  exo::study::MetricsAccumulator metrics(dt_s);
  std::vector<exo::study::Sample> samples;
  bool finite = true;
  if (!out_dir.empty()) {
    peer.OnTickStart([&] {
      // The controller's diagnostics stay in the firmware: zero here.
      const exo::study::Sample sample = exo::study::PlantSample(plant, peer.held_torque());
      finite = finite && sample.q.allFinite() && sample.error.allFinite();
      metrics.Add(sample);
      if ((peer.syncs() - 1) % static_cast<std::uint32_t>(csv_every) == 0) {
        samples.push_back(sample);
      }
    });
  }

  std::FILE* candump = nullptr;
  if (!candump_path.empty() && (candump = std::fopen(candump_path.c_str(), "w")) == nullptr) {
    std::fprintf(stderr, "exo-plant: cannot write %s\n", candump_path.c_str());
    return 1;
  }
  const std::string names[2] = {bus0, bus1};
  auto log_frame = [&](int bus, const exo::hal::CanFrame& f) {
    if (candump != nullptr) exo::plant::WriteCandumpLine(candump, names[bus].c_str(), f);
  };
  std::printf("exo-plant: %s on %s, %s\n", scenario.name.c_str(), (serial ? slcan0 : bus0).c_str(),
              (serial ? slcan1 : bus1).c_str());
  std::fflush(stdout);
  if (!ready_path.empty()) {
    std::FILE* ready = std::fopen(ready_path.c_str(), "w");
    if (ready == nullptr) {
      std::fprintf(stderr, "exo-plant: cannot write %s\n", ready_path.c_str());
      return 1;
    }
    std::fclose(ready);
  }
  // Frames are handled in the order they were sent across both buses. Reading bus 0, bus 1, then
  // bus 0 again and finding it empty leaves nothing unread that was sent before what was read
  // (vcan queues a frame to every reader before the sender's write returns; QEMU writes a UART's
  // byte to its socket when the image writes the data register): the batch is a consistent prefix
  // of the traffic. One system call per read. Over vcan the receive timestamps order the batch.
  // A serial line orders only its own frames, so the batch is ordered by the tick's structure:
  // the firmware sends SYNC on every bus back to back at the start of a tick, so whatever precedes
  // a bus's SYNC was sent before every bus's SYNC (the last tick's frames, the sensor's start
  // commands, which have no reply to wait for), and whatever follows it was sent after them.
  const auto feed = [&](int b, const exo::hal::CanFrame& frame) {
    log_frame(b, frame);
    peer.Feed(b, frame);
  };
  const auto is_sync = [](const exo::hal::CanFrame& frame) {
    std::uint8_t counter = 0;
    return exo::drivers::DecodeSync(frame, &counter) == exo::Status::kOk;
  };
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
    if (serial && (serial_buses[0].peer_closed() || serial_buses[1].peer_closed())) {
      break;
    }
    // Wait first: after a batch the firmware has yet to answer, so a read now would find nothing.
    pollfd fds[2] = {{handle(0), POLLIN, 0}, {handle(1), POLLIN, 0}};
    if (::poll(fds, 2, kPollMs) <= 0) {
      idle_waited_ms += kPollMs;
      if (started && idle_waited_ms > idle_ms) break;
      if (!started && idle_waited_ms > 60000) break;  // nobody came within a minute
      continue;
    }
    int count[2] = {0, 0};
    for (int read = 0, empty_after_other = 0; read < 8 && empty_after_other == 0; ++read) {
      const int b = read % 2;
      const int got = take_queued(b, &batch[b][count[b]], kBatch - count[b]);
      count[b] += got;
      empty_after_other = (read > 0 && got == 0) ? 1 : 0;
    }
    if (!serial) {
      for (int i0 = 0, i1 = 0; i0 < count[0] || i1 < count[1];) {
        const bool take1 = i0 == count[0] ||
                           (i1 < count[1] && batch[1][i1].timestamp_ns < batch[0][i0].timestamp_ns);
        feed(take1 ? 1 : 0, take1 ? batch[1][i1++] : batch[0][i0++]);
      }
    } else {
      // Segment by segment: every bus's frames up to its next SYNC, then the SYNCs.
      int next[2] = {0, 0};
      while (next[0] < count[0] || next[1] < count[1]) {
        for (int b = 0; b < 2; ++b) {
          while (next[b] < count[b] && !is_sync(batch[b][next[b]])) feed(b, batch[b][next[b]++]);
        }
        for (int b = 0; b < 2; ++b) {
          if (next[b] < count[b]) feed(b, batch[b][next[b]++]);
        }
      }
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
  if (peer.all_motors_released()) {
    std::printf("exo-plant: all actuators released (motor mode entered, then left)\n");
  }
  if (serial) {
    std::printf("exo-plant: %u / %u malformed SLCAN lines\n", serial_buses[0].malformed_lines(),
                serial_buses[1].malformed_lines());
  }
  if (!out_dir.empty()) {
    exo::study::RunResult result;
    result.metrics = metrics.Finish();
    result.ticks = peer.syncs();
    result.finite = finite;
    result.max_command_nm = peer.max_command_nm();
    result.ticks_over_budget = peer.ticks_over_budget();
    result.max_bus_bits = std::max(worst_bits[0], worst_bits[1]);
    std::filesystem::create_directories(out_dir);
    exo::study::WriteTimeSeries(out_dir + "/timeseries.csv", samples);
    exo::study::WriteMetricsJson(out_dir + "/metrics.json", scenario.name, controller_name, result);
    const bool plotted = exo::study::WritePlots(out_dir, scenario.name + " / " + controller_name);
    std::printf("exo-plant: ise %.6g ce %.6g chatter %.6g peak_force %.4g max_command_nm %.6g\n",
                result.metrics.ise, result.metrics.ce, result.metrics.chatter,
                result.metrics.peak_force, result.max_command_nm);
    std::printf(
        "exo-plant: wrote %s/timeseries.csv, metrics.json%s\n", out_dir.c_str(),
        plotted ? ", force.png, torque.png, surface.png" : " (no plots: gnuplot not found)");
  }
  if (g_stop != 0) return 130;
  return 0;
}
