#include "dbc.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "can/bit_field.hpp"

namespace exo::can {
namespace {

constexpr std::uint32_t kDbcExtendedIdBit = 0x80000000U;

const std::regex kVersionLine(R"re(^\s*VERSION\s+"([^"]*)")re");
const std::regex kNodesLine(R"re(^\s*BU_\s*:(.*)$)re");
const std::regex kMessageLine(R"re(^\s*BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)re");
// SG_ name [mux] : start|length@order sign (factor,offset) [min|max] "unit" receivers
const std::regex kSignalLine(
    R"re(^\s*SG_\s+(\w+)\s*(\w*)\s*:\s*(\d+)\s*\|\s*(\d+)\s*@\s*([01])\s*([+-])\s*)re"
    R"re(\(\s*([^,\s]+)\s*,\s*([^)\s]+)\s*\)\s*\[\s*([^|\s]+)\s*\|\s*([^\]\s]+)\s*\]\s*)re"
    R"re("([^"]*)"\s*(.*)$)re");
const std::regex kCycleTimeLine(R"re(^\s*BA_\s+"GenMsgCycleTime"\s+BO_\s+(\d+)\s+(\d+)\s*;)re");
const std::regex kStatementKeyword(R"re(^\s*(\w+))re");

std::size_t count_quotes(const std::string& line) {
  return static_cast<std::size_t>(std::count(line.begin(), line.end(), '"'));
}

std::vector<std::string> split_list(const std::string& text, const char* separators) {
  std::vector<std::string> items;
  std::size_t position = 0;
  while (position < text.size()) {
    const std::size_t begin = text.find_first_not_of(separators, position);
    if (begin == std::string::npos) {
      break;
    }
    const std::size_t end = text.find_first_of(separators, begin);
    items.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    position = end == std::string::npos ? text.size() : end;
  }
  return items;
}

class LineParser {
 public:
  LineParser(const std::string& source, std::size_t line) : source_(source), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw DbcParseError(source_ + ":" + std::to_string(line_) + ": " + what);
  }

  double number(const std::string& text) const {
    try {
      std::size_t used = 0;
      const double value = std::stod(text, &used);
      if (used == text.size()) {
        return value;
      }
    } catch (const std::exception&) {
    }
    fail("not a number: '" + text + "'");
  }

  std::uint64_t integer(const std::string& text) const {
    try {
      return std::stoull(text);
    } catch (const std::exception&) {
      fail("not an integer: '" + text + "'");
    }
  }

 private:
  const std::string& source_;
  std::size_t line_;
};

}  // namespace

std::int64_t DbcSignal::decode_raw(const can_frame& frame) const {
  if (!little_endian) {
    throw std::logic_error("DBC signal " + name + ": Motorola byte order is not supported");
  }
  const std::uint64_t word = load_word(frame);
  return is_signed ? extract_signed(word, start_bit, length)
                   : static_cast<std::int64_t>(extract_bits(word, start_bit, length));
}

double DbcSignal::decode(const can_frame& frame) const {
  return static_cast<double>(decode_raw(frame)) * factor + offset;
}

const DbcSignal* DbcMessage::find_signal(const std::string& signal_name) const {
  for (const DbcSignal& signal : signals) {
    if (signal.name == signal_name) {
      return &signal;
    }
  }
  return nullptr;
}

const DbcMessage* DbcFile::find_message(canid_t id) const {
  for (const DbcMessage& message : messages) {
    if (message.id == id) {
      return &message;
    }
  }
  return nullptr;
}

const DbcMessage* DbcFile::find_message(const std::string& name) const {
  for (const DbcMessage& message : messages) {
    if (message.name == name) {
      return &message;
    }
  }
  return nullptr;
}

DbcFile parse_dbc(std::istream& input, const std::string& source_name) {
  DbcFile dbc;
  DbcMessage* current_message = nullptr;  // the BO_ that following SG_ lines belong to
  bool inside_string = false;             // a skipped statement's quoted string spans lines
  std::string line;
  std::size_t line_number = 0;
  std::smatch match;

  while (std::getline(input, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (inside_string) {
      inside_string = count_quotes(line) % 2 == 0;
      continue;
    }
    const LineParser parser(source_name, line_number);
    std::string keyword;
    if (std::regex_search(line, match, kStatementKeyword)) {
      keyword = match[1];
    }

    if (keyword == "BO_") {
      if (!std::regex_match(line, match, kMessageLine)) {
        parser.fail("malformed message line (expected 'BO_ <id> <name>: <dlc> <sender>')");
      }
      DbcMessage message;
      const std::uint64_t raw_id = parser.integer(match[1]);
      message.extended = (raw_id & kDbcExtendedIdBit) != 0;
      message.id = static_cast<canid_t>(raw_id & ~std::uint64_t{kDbcExtendedIdBit});
      if (message.id > (message.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) {
        parser.fail("message id " + std::to_string(raw_id) + " does not fit its id format");
      }
      message.name = match[2];
      const std::uint64_t dlc = parser.integer(match[3]);
      if (dlc > CAN_MAX_DLEN) {
        parser.fail("message " + message.name + ": DLC " + std::to_string(dlc) +
                    " exceeds 8 (classic CAN only)");
      }
      message.dlc = static_cast<std::uint8_t>(dlc);
      message.sender = match[4];
      if (dbc.find_message(message.id) != nullptr) {
        parser.fail("duplicate message id " + std::to_string(message.id));
      }
      dbc.messages.push_back(std::move(message));
      current_message = &dbc.messages.back();
    } else if (keyword == "SG_") {
      if (current_message == nullptr) {
        parser.fail("signal outside a message (SG_ before any BO_)");
      }
      if (!std::regex_match(line, match, kSignalLine)) {
        parser.fail("malformed signal line");
      }
      if (match[2].length() != 0) {
        parser.fail("multiplexed signal " + match[1].str() + " is not supported");
      }
      DbcSignal signal;
      signal.name = match[1];
      signal.start_bit = static_cast<unsigned>(parser.integer(match[3]));
      signal.length = static_cast<unsigned>(parser.integer(match[4]));
      signal.little_endian = match[5] == "1";
      signal.is_signed = match[6] == "-";
      signal.factor = parser.number(match[7]);
      signal.offset = parser.number(match[8]);
      signal.minimum = parser.number(match[9]);
      signal.maximum = parser.number(match[10]);
      signal.unit = match[11];
      signal.receivers = split_list(match[12], ", \t");
      if (signal.length == 0 ||
          (signal.little_endian && signal.start_bit + signal.length > 8U * current_message->dlc)) {
        parser.fail("signal " + signal.name + " does not fit in the " +
                    std::to_string(current_message->dlc) + " bytes of message " +
                    current_message->name);
      }
      current_message->signals.push_back(std::move(signal));
    } else {
      current_message = nullptr;
      if (keyword == "VERSION" && std::regex_search(line, match, kVersionLine)) {
        dbc.version = match[1];
      } else if (keyword == "BU_" && std::regex_search(line, match, kNodesLine)) {
        dbc.nodes = split_list(match[1], " \t");
      } else if (keyword == "BA_" && line.find("\"GenMsgCycleTime\"") != std::string::npos) {
        if (!std::regex_search(line, match, kCycleTimeLine)) {
          parser.fail(
              "malformed GenMsgCycleTime attribute (expected 'BA_ \"GenMsgCycleTime\" BO_ "
              "<id> <ms>;')");
        }
        const std::uint64_t raw_id = parser.integer(match[1]);
        const auto id = static_cast<canid_t>(raw_id & ~std::uint64_t{kDbcExtendedIdBit});
        auto message = std::find_if(dbc.messages.begin(), dbc.messages.end(),
                                    [id](const DbcMessage& m) { return m.id == id; });
        if (message == dbc.messages.end()) {
          parser.fail("GenMsgCycleTime for unknown message id " + std::to_string(raw_id));
        }
        message->cycle_time_ms = static_cast<std::uint32_t>(parser.integer(match[2]));
      }
      inside_string = count_quotes(line) % 2 != 0;
    }
  }
  if (inside_string) {
    throw DbcParseError(source_name + ": unterminated quoted string at end of file");
  }
  return dbc;
}

DbcFile load_dbc_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    throw DbcParseError("cannot open DBC file " + path);
  }
  return parse_dbc(file, path);
}

std::vector<PeriodicFrame> periodic_frames(const DbcFile& dbc) {
  std::vector<PeriodicFrame> frames;
  for (const DbcMessage& message : dbc.messages) {
    if (!message.cycle_time_ms || *message.cycle_time_ms == 0) {
      throw std::invalid_argument("DBC message " + message.name +
                                  " has no GenMsgCycleTime: its bus load is unknown");
    }
    frames.push_back({message.id, message.extended, message.dlc, 1000.0 / *message.cycle_time_ms});
  }
  return frames;
}

}  // namespace exo::can
