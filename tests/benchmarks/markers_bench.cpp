// The marker datagram of the paper's two Optotrak markers (hardware/markers/marker_packet.h):
//   BM_DecodeVersion1TwoMarkers        the unauthenticated decode, 49 bytes (the baseline)
//   BM_DecodeVersion2TwoMarkers        the authenticated decode, 81 bytes: the tag verified
//                                      (crypto_auth_verify), then the same checks
//   BM_RejectForgedVersion2TwoMarkers  a forged tag: verified and refused
//   BM_EncodeVersion1TwoMarkers / BM_EncodeVersion2TwoMarkers  the sender's side
//   BM_ReceiverTick/authenticated:0|1  a MarkerReceiver under the RealtimeExecutor, 1 kHz ticks
//                                      back to back, a 2-marker frame every 10th tick (a 100 Hz
//                                      tracker), version 1 (the baseline) or version 2: counters
//                                      p50_ns / p99_ns / max_ns of the tick's compute time
//   BM_ReceiverTickFlood               version 2 with 20 forged datagrams per tick besides: the
//                                      per-update bound (max_authenticated_per_update) at work
// The receiver decodes at most one frame per tick at the tracker's rate, so the difference of the
// first two decodes is the tick's added cost per frame.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "dac/hardware/markers/marker_key.h"
#include "dac/hardware/markers/marker_packet.h"
#include "dac/hardware/markers/marker_receiver.h"
#include "dac/hardware/realtime/realtime_executor.h"

namespace hw = dac::hardware;

namespace {

hw::MarkerPacket TwoMarkers() {
  hw::MarkerPacket p;
  p.frame = 1'700'000'000'000'000ull;
  p.timestamp = 12.345;
  p.Add(-0.01f, 0.0f, 0.004f);
  p.Add(0.01f, 0.0f, 0.004f);
  return p;
}

hw::MarkerKey Key() {
  std::array<std::uint8_t, hw::MarkerKey::kSize> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 7 + 3);
  return hw::MarkerKey::FromBytes(k);
}

void Decode(benchmark::State& state, const std::vector<std::uint8_t>& bytes,
            const hw::MarkerDecodeOptions& options, bool expect_ok) {
  hw::MarkerPacket out;
  hw::MarkerDecodeError error;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bytes.data());
    const bool ok = hw::DecodeMarkerPacket(bytes, options, &out, &error);
    if (ok != expect_ok) state.SkipWithError("unexpected decode result");
    benchmark::DoNotOptimize(out.frame);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void BM_DecodeVersion1TwoMarkers(benchmark::State& state) {
  hw::MarkerDecodeOptions o;
  o.accept_unauthenticated = true;
  Decode(state, hw::Encode(TwoMarkers()), o, true);
}
BENCHMARK(BM_DecodeVersion1TwoMarkers);

void BM_DecodeVersion2TwoMarkers(benchmark::State& state) {
  const hw::MarkerKey key = Key();
  hw::MarkerDecodeOptions o;
  o.key = &key;
  Decode(state, hw::Encode(TwoMarkers(), key), o, true);
}
BENCHMARK(BM_DecodeVersion2TwoMarkers);

void BM_RejectForgedVersion2TwoMarkers(benchmark::State& state) {
  const hw::MarkerKey key = Key();
  hw::MarkerDecodeOptions o;
  o.key = &key;
  auto bytes = hw::Encode(TwoMarkers(), key);
  bytes.back() ^= 0x01;
  Decode(state, bytes, o, false);
}
BENCHMARK(BM_RejectForgedVersion2TwoMarkers);

void BM_EncodeVersion1TwoMarkers(benchmark::State& state) {
  const hw::MarkerPacket p = TwoMarkers();
  std::vector<std::uint8_t> buffer(hw::kMaxAuthenticatedMarkerPacketSize);
  for (auto _ : state) {
    benchmark::DoNotOptimize(hw::Encode(p, buffer));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeVersion1TwoMarkers);

void BM_EncodeVersion2TwoMarkers(benchmark::State& state) {
  const hw::MarkerPacket p = TwoMarkers();
  const hw::MarkerKey key = Key();
  std::vector<std::uint8_t> buffer(hw::kMaxAuthenticatedMarkerPacketSize);
  for (auto _ : state) {
    benchmark::DoNotOptimize(hw::Encode(p, key, buffer));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeVersion2TwoMarkers);

/// `ticks` 1 ms ticks of a MarkerReceiver; a frame every 10th (signed if `authenticated`) and
/// `forged` forged datagrams per tick, sent from the tick's monitor.
void ReceiverTicks(benchmark::State& state, bool authenticated, int forged) {
  constexpr int kTicks = 10'000;
  const hw::MarkerKey key = Key();
  hw::MarkerReceiverConfig cfg;
  cfg.bind = hw::Endpoint::Loopback(0);
  if (authenticated) {
    cfg.key = key;
  } else {
    cfg.accept_unauthenticated = true;
  }
  hw::MarkerReceiver rx(cfg);
  hw::RealtimeExecutorConfig config;
  config.tick_source = hw::TickSource::kExternal;
  config.realtime = hw::RealtimeConfig::kIgnore;
  config.histogram_bin_width = std::chrono::nanoseconds(100);
  config.histogram_bins = 100'000;  // 0…10 ms
  hw::RealtimeExecutor executor(rx, nullptr, config);
  executor.Initialize();
  const hw::Endpoint to = rx.GetSocket(executor.get_context()).local();
  hw::UdpSocket tx(hw::Endpoint::Loopback(0));
  hw::MarkerPacket p = TwoMarkers();
  std::vector<std::uint8_t> frame(hw::kMaxAuthenticatedMarkerPacketSize);
  std::vector<std::uint8_t> bad = hw::Encode(p, key);
  bad.back() ^= 0x01;
  std::int64_t tick = 0;
  executor.set_monitor([&](const hw::TickInfo&, const dac::systems::Context&) {
    if (++tick % 10 == 0) {
      ++p.frame;
      const std::size_t n = authenticated ? hw::Encode(p, key, frame) : hw::Encode(p, frame);
      tx.Send(std::span<const std::uint8_t>(frame.data(), n), to);
    }
    for (int i = 0; i < forged; ++i) tx.Send(bad, to);
    return hw::TickAction::kContinue;
  });
  executor.Run(0.1);  // the first frames: the cloud takes its size
  executor.ResetStatistics();
  for (auto _ : state) {
    executor.Run(kTicks * 0.001);
    benchmark::DoNotOptimize(executor.statistics().ticks);
  }
  const auto& compute = executor.statistics().compute_time;
  state.counters["p50_ns"] = static_cast<double>(compute.Percentile(0.50));
  state.counters["p99_ns"] = static_cast<double>(compute.Percentile(0.99));
  state.counters["max_ns"] = static_cast<double>(compute.max_ns());
  const hw::MarkerStreamStats& st = rx.GetState(executor.get_context()).status.stats;
  state.counters["accepted"] = static_cast<double>(st.accepted);
  state.counters["rejected"] = static_cast<double>(st.rejected_total());
}

void BM_ReceiverTick(benchmark::State& state) { ReceiverTicks(state, state.range(0) != 0, 0); }
BENCHMARK(BM_ReceiverTick)->ArgName("authenticated")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_ReceiverTickFlood(benchmark::State& state) { ReceiverTicks(state, true, 20); }
BENCHMARK(BM_ReceiverTickFlood)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
