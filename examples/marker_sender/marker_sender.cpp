// dac_marker_sender — streams marker frames over UDP in the marker datagram format
// (hardware/markers/marker_packet.h), as the Optotrak stream of the paper (§III.D), for
// MarkerReceiver on the controller's side.
//
//   dac_marker_sender --remote HOST:PORT (--key FILE | --unauthenticated)
//                     [--bind HOST:PORT] [--rate HZ] [--duration S]
//                     [--drop-after S] [--first-frame N]
//                     [--csv FILE [--loop]]
//                     [--markers N] [--amplitude M] [--frequency HZ] [--centre x,y,z]
//                     [--rise M] [--rise-start S] [--rise-time S]
//
// Authentication, one of (required):
//   --key FILE         sign every frame: version 2 of the datagram, a crypto_auth tag with the
//                      32-byte key in FILE (hardware/markers/marker_key.h; refused if its group or
//                      others may read it). The receiver needs the same file (--marker-key).
//   --unauthenticated  send version 1, without a tag: any host that reaches the receiver's port
//                      can then send frames too. Only for receivers configured to take it.
//
// Frames are sent at --rate Hz (default 100) from t = 0 until --duration s (default 10), frame
// numbers counting up from --first-frame: by default 0 unsigned, and, signed, the wall clock in
// µs since 1970 at the start, so a restarted sender continues above the frames it sent before
// (a receiver never takes an authenticated frame below its newest: the replay guard). Each
// packet's timestamp is t, the seconds since the sender started (its own clock), or with
// --clock realtime the frame's capture time on CLOCK_REALTIME (s since 1970: with both hosts'
// clocks synchronised, chrony or PTP, the receiver's --marker-clock synchronised turns it into
// the latency it compensates). --delay S sends each frame S after its capture (a tracker's
// latency, for tests on one machine). With --drop-after
// S it sends nothing from t = S on but keeps running until --duration (a stream that stops: the
// stale-stream fault test).
//
// Motion, one of:
//   --csv FILE   a text file of rows "t, x1, y1, z1, x2, y2, z2, …" (comma or whitespace
//                separated; t in s, increasing; positions in m; the same number of markers on
//                every row). Lines starting with '#' and a first line that is not numeric (a
//                header) are skipped. A marker whose three fields are "nan" (or empty) is sent as
//                invisible. At time t the sender sends the last row with row.t ≤ t (sample and
//                hold; before the first row, the first row); after the last row it holds it, or
//                with --loop starts the file again (period = last t + one row interval).
//   (default)    the built-in phantom: N markers (--markers, default 2) on the gel patch of
//                dac::constraints::PhantomDynamics (default options: a flat patch at the origin,
//                normal +z), at the phantom's default marker offsets (±1 cm along u) for N = 2,
//                at the centre for N = 1, else on a 1 cm circle about the centre. They move
//                together (a marker plate on the patch centre) along the normal by
//                z(t) = A sin(2π f t), A = --amplitude (default 0.01 m), f = --frequency
//                (default 0.45 Hz): the paper's phantom surface motion (about 1 cm at 0.45 Hz).
//                With --rise H the plate also rises by H m (negative: sinks) along the normal,
//                smoothly (smoothstep) over --rise-time s (default 2) from --rise-start s
//                (default 0): the surface rises into a resting tool, for runs against the
//                emulated KRC, which has no operator to bring the tool to the surface. The
//                motion is dac::hardware::PhantomMarkerMotion (hardware/markers/
//                phantom_marker_motion.h), so a simulation can replay it exactly.
//
// Prints one line "dac_marker_sender: …" at the start and one "stats sent=… send_failures=…
// last_frame=…" at the end. Exit status: 0 after a run, 2 for bad arguments, 1 for any other
// error. Stops early on SIGINT/SIGTERM.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "dac/hardware/markers/marker_key.h"
#include "dac/hardware/markers/marker_packet.h"
#include "dac/hardware/markers/phantom_marker_motion.h"
#include "dac/hardware/net/udp_socket.h"
#include "dac/systems/constraints/phantom_dynamics.h"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

dac::hardware::Endpoint ParseEndpoint(const std::string& text, const std::string& option) {
  try {
    return dac::hardware::Endpoint::ParseHostPort(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + " " + e.what());
  }
}

struct Row {
  double t = 0;
  std::vector<double> xyz;  ///< 3 per marker, NaN = invisible
};

/// The fields of a line: comma-separated (each trimmed; an empty field is kept) if the line has a
/// comma, else whitespace-separated.
std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  if (line.find(',') == std::string::npos) {
    std::istringstream in(line);
    for (std::string f; in >> f;) out.push_back(f);
    return out;
  }
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) {
    const auto b = cur.find_first_not_of(" \t\r");
    const auto e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
  }
  if (line.back() == ',') out.emplace_back();
  return out;
}

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) {
    *v = std::nan("");
    return true;
  }
  try {
    std::size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<Row> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--csv: cannot open '" + path + "'");
  std::vector<Row> rows;
  std::string line;
  int line_no = 0;
  std::size_t markers = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> f = Fields(line.substr(first));
    Row row;
    std::vector<double> values;
    bool numeric = true;
    for (const auto& s : f) {
      double v = 0;
      if (!ParseNumber(s, &v)) {
        numeric = false;
        break;
      }
      values.push_back(v);
    }
    const std::string where = path + ":" + std::to_string(line_no);
    if (!numeric) {
      if (rows.empty() && markers == 0) continue;  // a header line
      throw std::invalid_argument("--csv " + where + ": not a number in '" + line + "'");
    }
    if (values.size() < 4 || (values.size() - 1) % 3 != 0) {
      throw std::invalid_argument("--csv " + where + ": " + std::to_string(values.size()) +
                                  " columns; expected t and 3 per marker");
    }
    const std::size_t n = (values.size() - 1) / 3;
    if (markers != 0 && n != markers) {
      throw std::invalid_argument("--csv " + where + ": " + std::to_string(n) +
                                  " markers, earlier rows have " + std::to_string(markers));
    }
    if (n > dac::hardware::kMaxMarkers) {
      throw std::invalid_argument("--csv " + where + ": " + std::to_string(n) +
                                  " markers, at most " +
                                  std::to_string(dac::hardware::kMaxMarkers));
    }
    markers = n;
    row.t = values[0];
    if (!std::isfinite(row.t) || (!rows.empty() && !(row.t > rows.back().t))) {
      throw std::invalid_argument("--csv " + where + ": time " + std::to_string(row.t) +
                                  " must be finite and increasing");
    }
    row.xyz.assign(values.begin() + 1, values.end());
    for (double v : row.xyz) {
      if (std::isinf(v)) throw std::invalid_argument("--csv " + where + ": infinite coordinate");
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw std::invalid_argument("--csv '" + path + "': no data rows");
  return rows;
}

// The command line, as parsed.
struct Options {
  std::string remote, bind = "0.0.0.0:0", csv, key_file, clock = "run";
  double delay = 0;
  bool unauthenticated = false;
  double rate = 100, duration = 10, drop_after = -1, amplitude = 0.01, frequency = 0.45;
  double rise = 0, rise_start = 0, rise_time = 2;
  std::uint64_t first_frame = 0;
  bool first_frame_given = false;
  int markers = 2;
  bool loop = false;
  std::vector<double> centre;
};

// Declares every option on `app` (the header's list).
void DeclareOptions(CLI::App& app, Options& o) {
  app.add_option("--remote", o.remote, "the receiver's endpoint HOST:PORT")->required();
  app.add_option("--bind", o.bind, "the sender's own endpoint HOST:PORT (port 0: any)");
  app.add_option("--rate", o.rate, "frames per second")->check(CLI::Range(0.1, 10000.0));
  app.add_option("--clock", o.clock,
                 "run: timestamps in s since the start; realtime: each frame's capture time on "
                 "CLOCK_REALTIME (for a receiver with --marker-clock synchronised)")
      ->check(CLI::IsMember({"run", "realtime"}));
  app.add_option("--delay", o.delay,
                 "s between a frame's capture and its sending (a tracker's lag)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duration", o.duration, "run time in s, then exit")->check(CLI::Range(0.0, 1e6));
  app.add_option("--drop-after", o.drop_after, "stop sending after this many s (keep running)")
      ->check(CLI::Range(0.0, 1e6));
  auto* key_opt =
      app.add_option("--key", o.key_file, "sign frames with this 32-byte key file (v2)");
  auto* unauth_opt =
      app.add_flag("--unauthenticated", o.unauthenticated, "send version 1, without a tag");
  key_opt->excludes(unauth_opt);
  app.add_option("--first-frame", o.first_frame, "number of the first frame")
      ->each([&o](const std::string&) { o.first_frame_given = true; });
  auto* csv_opt =
      app.add_option("--csv", o.csv, "rows t,x1,y1,z1,x2,... (m)")->check(CLI::ExistingFile);
  app.add_flag("--loop", o.loop, "repeat the CSV file")->needs(csv_opt);
  app.add_option("--markers", o.markers, "phantom: number of markers")
      ->check(CLI::Range(1, static_cast<int>(dac::hardware::kMaxMarkers)))
      ->excludes(csv_opt);
  app.add_option("--amplitude", o.amplitude, "phantom: motion amplitude along the normal (m)")
      ->check(CLI::Range(0.0, 1.0))
      ->excludes(csv_opt);
  app.add_option("--frequency", o.frequency, "phantom: motion frequency (Hz)")
      ->check(CLI::Range(0.0, 100.0))
      ->excludes(csv_opt);
  app.add_option("--centre", o.centre, "phantom: patch centre x,y,z (m)")
      ->delimiter(',')
      ->expected(3)
      ->excludes(csv_opt);
  app.add_option("--rise", o.rise, "phantom: rise of the plate along the normal (m)")
      ->check(CLI::Range(-1.0, 1.0))
      ->excludes(csv_opt);
  app.add_option("--rise-start", o.rise_start, "phantom: when the rise starts (s)")
      ->check(CLI::Range(0.0, 1e6))
      ->excludes(csv_opt);
  app.add_option("--rise-time", o.rise_time, "phantom: duration of the rise (s, 0: a step)")
      ->check(CLI::Range(0.0, 1e6))
      ->excludes(csv_opt);
}

// The built-in phantom's marker plate (the header's "(default)").
dac::hardware::PhantomMarkerMotion PhantomMotion(const Options& o) {
  dac::constraints::PhantomOptions opt;
  if (!o.centre.empty()) opt.centre = Eigen::Vector3d(o.centre[0], o.centre[1], o.centre[2]);
  const dac::constraints::PhantomDynamics phantom(opt);
  std::vector<Eigen::Vector2d> uv;
  if (o.markers == 2) {
    uv = opt.marker_offsets;
  } else if (o.markers == 1) {
    uv = {Eigen::Vector2d::Zero()};
  } else {
    for (int i = 0; i < o.markers; ++i) {
      const double a = 2.0 * std::numbers::pi * i / o.markers;
      uv.emplace_back(0.01 * std::cos(a), 0.01 * std::sin(a));
    }
  }
  dac::hardware::PhantomMarkerMotion motion;
  motion.rest.resize(3, static_cast<Eigen::Index>(uv.size()));
  for (std::size_t i = 0; i < uv.size(); ++i) {
    motion.rest.col(static_cast<Eigen::Index>(i)) = phantom.RestPoint(uv[i].x(), uv[i].y());
  }
  motion.normal = phantom.normal();
  motion.amplitude = o.amplitude;
  motion.frequency = o.frequency;
  motion.rise = o.rise;
  motion.rise_start = o.rise_start;
  motion.rise_time = o.rise_time;
  motion.Validate();
  return motion;
}

// Where the markers are at capture time t: a CSV file's rows (sample and hold, or looped) or the
// phantom's plate.
class MarkerSource {
 public:
  explicit MarkerSource(const Options& o) : loop_(o.loop) {
    if (o.csv.empty()) {
      motion_ = PhantomMotion(o);
      return;
    }
    rows_ = ReadCsv(o.csv);
    const double step =
        rows_.size() > 1 ? rows_[rows_.size() - 1].t - rows_[rows_.size() - 2].t : 1.0;
    period_ = rows_.back().t - rows_.front().t + step;
  }
  Eigen::Index num_markers() const { return motion_.rest.cols(); }

  // The markers at t into packet (after the packet's count was reset).
  void Fill(double t, dac::hardware::MarkerPacket* packet) {
    if (rows_.empty()) {
      motion_.Positions(t, &positions_);
      for (Eigen::Index i = 0; i < motion_.rest.cols(); ++i) {
        packet->Add(static_cast<float>(positions_[3 * i]),
                    static_cast<float>(positions_[3 * i + 1]),
                    static_cast<float>(positions_[3 * i + 2]));
      }
      return;
    }
    double tc = t + rows_.front().t;
    if (loop_) tc = rows_.front().t + std::fmod(t, period_);
    std::size_t r = 0;
    while (r + 1 < rows_.size() && rows_[r + 1].t <= tc) ++r;
    const auto& xyz = rows_[r].xyz;
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
      const bool vis =
          std::isfinite(xyz[i]) && std::isfinite(xyz[i + 1]) && std::isfinite(xyz[i + 2]);
      packet->Add(vis ? static_cast<float>(xyz[i]) : 0.0f,
                  vis ? static_cast<float>(xyz[i + 1]) : 0.0f,
                  vis ? static_cast<float>(xyz[i + 2]) : 0.0f, vis);
    }
  }

 private:
  bool loop_;
  std::vector<Row> rows_;
  double period_ = 0;
  dac::hardware::PhantomMarkerMotion motion_;
  Eigen::VectorXd positions_;
};

void PrintStart(const Options& o, const dac::hardware::UdpSocket& socket,
                const dac::hardware::Endpoint& to, bool signed_frames, const MarkerSource& source) {
  std::printf(
      "dac_marker_sender: bound %s, sending %s %s to %s at %g Hz for %g s%s\n",
      socket.local().ToString().c_str(),
      signed_frames ? ("signed (version 2, key " + o.key_file + ")").c_str()
                    : "UNAUTHENTICATED (version 1)",
      o.csv.empty() ? ("a phantom of " + std::to_string(source.num_markers()) + " markers").c_str()
                    : ("'" + o.csv + "'").c_str(),
      to.ToString().c_str(), o.rate, o.duration,
      o.drop_after >= 0 ? (", dropping after " + std::to_string(o.drop_after) + " s").c_str() : "");
  std::fflush(stdout);
}

// Sends the frames until the duration (or a signal) and prints the stats line.
void Stream(const Options& o, const std::optional<dac::hardware::MarkerKey>& key,
            std::uint64_t first_frame, dac::hardware::UdpSocket& socket,
            const dac::hardware::Endpoint& to, MarkerSource& source) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  dac::hardware::MarkerPacket packet;
  std::vector<std::uint8_t> buffer(dac::hardware::kMaxAuthenticatedMarkerPacketSize);
  std::uint64_t sent = 0, failures = 0, frame = first_frame;
  bool any = false;
  const double wall_start_s =  // CLOCK_REALTIME
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (std::uint64_t k = 0; !g_stop; ++k) {
    const double t = static_cast<double>(k) / o.rate;  // the capture time, since the start
    if (t > o.duration) break;
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(t + o.delay)));
    if (o.drop_after >= 0 && t >= o.drop_after) continue;
    packet.count = 0;
    packet.frame = frame;
    packet.timestamp = o.clock == "realtime" ? wall_start_s + t : t;
    source.Fill(t, &packet);
    const std::size_t size =
        key ? dac::hardware::Encode(packet, *key, buffer) : dac::hardware::Encode(packet, buffer);
    if (socket.Send(std::span<const std::uint8_t>(buffer.data(), size), to)) {
      ++sent;
    } else {
      ++failures;
    }
    any = true;
    ++frame;
  }
  std::printf("stats sent=%llu send_failures=%llu last_frame=%lld\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(failures),
              any ? static_cast<long long>(frame - 1) : -1LL);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Streams marker frames over UDP (the dac marker datagram)"};
  Options o;
  DeclareOptions(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (o.key_file.empty() && !o.unauthenticated) {
    std::fprintf(stderr,
                 "dac_marker_sender: error: give --key FILE (signed frames, version 2) or, on "
                 "purpose, --unauthenticated (version 1: anyone on the network can send frames)\n");
    return 2;
  }
  try {
    const auto to = ParseEndpoint(o.remote, "--remote");
    std::optional<dac::hardware::MarkerKey> key;
    if (!o.key_file.empty()) key = dac::hardware::MarkerKey::FromFile(o.key_file);
    std::uint64_t first_frame = o.first_frame;
    if (key && !o.first_frame_given) {  // signed: above every frame a previous run sent
      first_frame =
          static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                         std::chrono::system_clock::now().time_since_epoch())
                                         .count());
    }
    dac::hardware::UdpSocket socket(ParseEndpoint(o.bind, "--bind"));
    MarkerSource source(o);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    PrintStart(o, socket, to, key.has_value(), source);
    Stream(o, key, first_frame, socket, to, source);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "dac_marker_sender: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dac_marker_sender: %s\n", e.what());
    return 1;
  }
}
