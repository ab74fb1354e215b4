#pragma once
// Test-only: the DBC reader that checks deploy/can/hualex.dbc against the codec (no production
// code reads DBC files).

// A small reader of the DBC format: enough for deploy/can/hualex.dbc and for files like it.
// Understood: BU_ (nodes), BO_ (messages), SG_ (signals, without multiplexing), the message
// attribute BA_ "GenMsgCycleTime" BO_ <id> <ms>. Every other statement (VERSION, NS_, BS_, CM_,
// BA_DEF_, VAL_, ...) is skipped, including quoted strings that span lines.

#include <linux/can.h>

#include <cstdint>
#include <istream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "can/bus_load.hpp"

namespace exo::can {

class DbcParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DbcSignal {
  std::string name;
  unsigned start_bit = 0;
  unsigned length = 0;
  bool little_endian = true;  // "@1" Intel; "@0" Motorola
  bool is_signed = false;     // "-" two's complement
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;

  // Physical value of this signal in `frame` (raw * factor + offset). Intel signals only: throws
  // std::logic_error for Motorola byte order, which this protocol does not use.
  double decode(const can_frame& frame) const;
  std::int64_t decode_raw(const can_frame& frame) const;
};

struct DbcMessage {
  canid_t id = 0;  // without the DBC's extended-id bit (0x80000000)
  bool extended = false;
  std::string name;
  std::uint8_t dlc = 0;
  std::string sender;
  std::vector<DbcSignal> signals;
  std::optional<std::uint32_t> cycle_time_ms;  // GenMsgCycleTime

  const DbcSignal* find_signal(const std::string& signal_name) const;
};

struct DbcFile {
  std::string version;
  std::vector<std::string> nodes;
  std::vector<DbcMessage> messages;

  const DbcMessage* find_message(canid_t id) const;
  const DbcMessage* find_message(const std::string& name) const;
};

// Throws DbcParseError("<source>:<line>: <what>") on malformed BO_/SG_/BA_ lines.
DbcFile parse_dbc(std::istream& input, const std::string& source_name = "<dbc>");
DbcFile load_dbc_file(const std::string& path);

// The periodic frames of a DBC: rate = 1000 / GenMsgCycleTime. Throws std::invalid_argument
// naming the message when one has no (or a zero) cycle time, since its load would be unknown.
std::vector<PeriodicFrame> periodic_frames(const DbcFile& dbc);

}  // namespace exo::can
