# exo_can: the node-controller CAN protocol (codec, CRC, counters), the bus-load
# calculation, the CanBus interface with its udp and socketcan backends, candump log files.
exo_library(exo_can
  SOURCES
    bus_load.cpp
    can_bus.cpp
    candump_log.cpp
    crc8.cpp
    frame_decoder.cpp
    protocol.cpp
    rolling_counter.cpp
    socket_can_bus.cpp
    socket_util.cpp
    udp_can_bus.cpp
  LIBS Threads::Threads)
