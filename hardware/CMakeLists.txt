# dac_hardware: the whole hardware/ folder in one library (namespace dac::hardware).
#   fri/  FRI 1.x codec, sequence tracking, KRC interface logic, PC client and session,
#         the FriRobot block and the emulated KRC (KrcEmulator)
#   net/  POSIX UDP socket
#   markers/  the marker stream datagram (codec; version 2 authenticated with MarkerKey, libsodium),
#             the MarkerReceiver and MarkerPositions blocks, the phantom marker motion
#             dac_marker_sender streams
#   safety/   the SafetyMonitor block (torque clamp, limits, stale cloud, FRI faults)
# dac_realtime: hardware/realtime/ (namespace dac::hardware too), a library of its own because it
#   needs only the framework (no Simbody): the RealtimeExecutor, the LogRing and the CsvLogWriter.
# hardware/ depends on systems/, never the reverse.
dac_add_library(hardware
  SOURCES
    fri/fri_packet.cpp
    fri/sequence_tracker.cpp
    fri/krc_link.cpp
    fri/fri_client.cpp
    fri/fri_pc_session.cpp
    fri/fri_robot.cpp
    fri/krc_emulator.cpp
    net/udp_socket.cpp
    markers/marker_packet.cpp
    markers/marker_key.cpp
    markers/marker_receiver.cpp
    markers/marker_positions.cpp
    markers/phantom_marker_motion.cpp
    safety/safety_monitor.cpp
  DEPS dac::framework dac::constraints dac::multibody Threads::Threads
  PRIVATE_DEPS ${DAC_SODIUM_LIBRARY})

dac_add_library(realtime
  SOURCES
    realtime/realtime_executor.cpp
    realtime/log_ring.cpp
    realtime/csv_log_writer.cpp
  DEPS dac::framework Threads::Threads)
