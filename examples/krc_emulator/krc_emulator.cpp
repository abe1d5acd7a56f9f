// dac_krc_emulator — an emulated KUKA KRC2lr + LWR 4+ speaking FRI 1.x on UDP (KrcEmulator).
//
//   dac_krc_emulator --remote HOST:PORT [--bind HOST:PORT] [--cycle-ms N] [--duration S]
//                    [--drop-rate p] [--delay-ms d] [--delay-rate p] [--duplicate-rate p]
//                    [--reorder-rate p] [--corrupt-rate p] [--wrong-size-rate p]
//                    [--late-send-ms d] [--late-send-rate p] [--force-mon-at S] [--faults-from S]
//                    [--seed N] [--urdf PATH] [--q0 a,b,c,d,e,f,g]
//                    [--armature-estimate] [--answer-wait-ms D]
//
// Sends a measurement to the PC at HOST:PORT every cycle, applies the PC's torque commands to
// the simulated robot (plus its own gravity compensation, as the KRC does) and stops by itself
// after --duration seconds (or on SIGINT/SIGTERM). Prints one line of key=value statistics at the
// end. --armature-estimate adds the LWR's rotor inertia estimate (multibody::
// Lwr4PlusArmatureEstimate, as the simulated experiments do) to the emulated arm: without it the
// wrist's inertia is the link's alone (≈ 1e-4 kg m²) and a controller written for the real arm
// can make it chatter. --answer-wait-ms D (tests only: lockstep) lets a cycle whose answer has not
// arrived wait up to D ms more for it, so that a stalled host never makes an answer late and two
// runs are the same cycle for cycle (KrcEmulatorConfig::answer_wait). Exit status: 0 after a run, 2
// for bad arguments, 1 for any other error.
#include <csignal>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dac/diagrams/package_data.h"
#include "dac/hardware/fri/krc_emulator.h"
#include "dac/systems/multibody/robot_model.h"

namespace {

dac::hardware::KrcEmulator* g_emulator = nullptr;

extern "C" void OnSignal(int) {
  if (g_emulator != nullptr) g_emulator->Stop();
}

dac::hardware::Endpoint ParseEndpoint(const std::string& text, const std::string& option) {
  try {
    return dac::hardware::Endpoint::ParseHostPort(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + " " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Emulated KUKA KRC (FRI 1.x) with an LWR 4+ on UDP"};
  std::string remote, bind = "0.0.0.0:0", urdf = "package://dac/models/lwr4plus.urdf";
  int cycle_ms = 1;
  double duration = 10, delay_ms = 0, late_send_ms = 0, force_mon_at = -1;
  dac::hardware::KrcFaultInjection faults;
  std::vector<double> q0;
  bool armature = false;
  app.add_option("--remote", remote, "the PC's FRI endpoint HOST:PORT")->required();
  app.add_option("--bind", bind, "the KRC's own endpoint HOST:PORT (port 0: any)");
  app.add_option("--cycle-ms", cycle_ms, "FRI cycle in ms (friOpen)")->check(CLI::Range(1, 100));
  app.add_option("--duration", duration, "run time in s, then exit")->check(CLI::Range(0.0, 1e6));
  app.add_option("--drop-rate", faults.drop_rate, "fraction of measurements lost")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-ms", delay_ms, "extra delay of measurements in ms")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--delay-rate", faults.delay_rate, "fraction of measurements delayed")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duplicate-rate", faults.duplicate_rate, "fraction of measurements sent twice")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--reorder-rate", faults.reorder_rate, "fraction of measurements sent late")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt-rate", faults.corrupt_rate, "fraction of measurements made invalid")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--wrong-size-rate", faults.wrong_size_rate,
                 "fraction of measurements 16 bytes short/long")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--late-send-ms", late_send_ms, "send measurements this late (a slow host)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--late-send-rate", faults.late_send_rate, "fraction of cycles sent late")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--force-mon-at", force_mon_at, "drop CMD -> MON by itself at this KRC time (s)");
  app.add_option("--faults-from", faults.start, "KRC time (s) from which the rates apply")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--seed", faults.seed, "seed of the fault injection");
  app.add_option("--urdf", urdf, "robot model (7 joints): a URDF file or package://dac/models/...");
  app.add_option("--q0", q0, "initial joint positions (rad), 7 values")->delimiter(',');
  app.add_flag("--armature-estimate", armature, "add the LWR's rotor inertia estimate");
  double answer_wait_ms = 0;
  app.add_option("--answer-wait-ms", answer_wait_ms,
                 "lockstep for tests: wait this long more for a late answer (a real KRC: 0)")
      ->check(CLI::Range(0.0, 10000.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    dac::hardware::KrcEmulatorConfig cfg;
    cfg.remote = ParseEndpoint(remote, "--remote");
    cfg.bind = ParseEndpoint(bind, "--bind");
    cfg.cycle = cycle_ms * 1e-3;
    cfg.duration = duration;
    faults.delay = delay_ms * 1e-3;
    faults.late_send = late_send_ms * 1e-3;
    faults.force_monitor_at = force_mon_at;
    cfg.faults = faults;
    cfg.answer_wait = answer_wait_ms * 1e-3;
    cfg.record = false;
    if (!q0.empty()) {
      cfg.initial_positions =
          Eigen::Map<const Eigen::VectorXd>(q0.data(), static_cast<Eigen::Index>(q0.size()));
    }
    dac::multibody::RobotModelOptions model_options;
    if (armature) model_options.armature = dac::multibody::Lwr4PlusArmatureEstimate();
    auto model = dac::diagrams::LoadRobotModel(urdf, model_options);
    dac::hardware::KrcEmulator emulator(std::move(model), cfg);
    g_emulator = &emulator;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::printf("dac_krc_emulator: bound %s, sending to %s every %d ms for %g s\n",
                emulator.local().ToString().c_str(), cfg.remote.ToString().c_str(), cycle_ms,
                duration);
    std::fflush(stdout);
    emulator.Run();
    g_emulator = nullptr;
    const auto& s = emulator.stats();
    std::printf(
        "stats cycles=%llu cycles_in_cmd=%llu cmd_entries=%llu commanded=%llu extrapolated=%llu "
        "overruns=%llu late_sends=%llu timely=%llu late=%llu duplicate_cmds=%llu "
        "rejected_cmds=%llu sent=%llu "
        "dropped=%llu delayed=%llu duplicated=%llu reordered=%llu corrupted=%llu wrong_size=%llu "
        "state=%s quality=%s monitor_reason=\"%s\" answer_rate=%.3f latency_us=%.1f "
        "jitter_us=%.1f miss_counter=%u\n",
        static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.cycles_in_cmd),
        static_cast<unsigned long long>(s.cmd_entries),
        static_cast<unsigned long long>(s.commanded_cycles),
        static_cast<unsigned long long>(s.extrapolated_cycles),
        static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.late_sends),
        static_cast<unsigned long long>(s.commands_timely),
        static_cast<unsigned long long>(s.commands_late),
        static_cast<unsigned long long>(s.commands_duplicate),
        static_cast<unsigned long long>(s.commands_rejected[0] + s.commands_rejected[1] +
                                        s.commands_rejected[2] + s.commands_rejected[3] +
                                        s.commands_rejected[4]),
        static_cast<unsigned long long>(s.sent), static_cast<unsigned long long>(s.dropped),
        static_cast<unsigned long long>(s.delayed), static_cast<unsigned long long>(s.duplicated),
        static_cast<unsigned long long>(s.reordered), static_cast<unsigned long long>(s.corrupted),
        static_cast<unsigned long long>(s.wrong_size),
        std::string(dac::hardware::fri::ToString(s.state)).c_str(),
        std::string(dac::hardware::fri::ToString(s.quality)).c_str(),
        dac::hardware::ToString(s.monitor_reason), s.interface_stats.answer_rate,
        1e6 * s.interface_stats.latency, 1e6 * s.interface_stats.jitter,
        s.interface_stats.miss_counter);
    if (s.limit_violations > 0) {
      const auto& v = s.first_limit_violation;
      std::printf("limit exceeded first at t=%.3f s: joint A%d %s %.4f, limit %.4f\n", v.time,
                  v.joint, v.velocity ? "velocity (rad/s)" : "position (rad)", v.value, v.limit);
    }
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "dac_krc_emulator: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dac_krc_emulator: %s\n", e.what());
    return 1;
  }
}
