// candump log files: our writer and reader, and interchange with can-utils' own converters.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "can/candump_log.hpp"

namespace exo::can {
namespace {

using std::chrono::microseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

can_frame make_frame(canid_t id, std::vector<std::uint8_t> bytes) {
  can_frame frame{};
  frame.can_id = id;
  frame.len = static_cast<std::uint8_t>(bytes.size());
  // std::copy, not memcpy: an empty vector's data() may be null (UB for memcpy, UBSan says so).
  std::copy(bytes.begin(), bytes.end(), frame.data);
  return frame;
}

void expect_same(const can_frame& a, const can_frame& b) {
  EXPECT_EQ(a.can_id, b.can_id);
  EXPECT_EQ(a.len, b.len);
  EXPECT_EQ(a.len8_dlc, b.len8_dlc);
  EXPECT_EQ(std::memcmp(a.data, b.data, CAN_MAX_DLEN), 0);
}

std::vector<can_frame> sample_frames() {
  std::vector<can_frame> frames = {
      make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}),
      make_frame(0x12345678 | CAN_EFF_FLAG, {0x01, 0x02}),
      make_frame(0x7FF, {}),
      make_frame(0x010 | CAN_RTR_FLAG, {}),
      make_frame(0x000, {0, 1, 2, 3, 4, 5, 6, 0xFF}),
  };
  can_frame remote_with_length{};
  remote_with_length.can_id = 0x020 | CAN_RTR_FLAG;
  remote_with_length.len = 4;
  frames.push_back(remote_with_length);
  can_frame raw_dlc = make_frame(0x321, {8, 7, 6, 5, 4, 3, 2, 1});
  raw_dlc.len8_dlc = 0xC;
  frames.push_back(raw_dlc);
  return frames;
}

std::filesystem::path scratch_directory() {
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / ("exo_candump_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(directory);
  return directory;
}

TEST(CandumpLog, WritesTheCandumpLogFormat) {
  char line[kMaxCandumpLineLength];
  const nanoseconds stamp = seconds(1700000000) + microseconds(123456) + nanoseconds(789);
  std::size_t length =
      format_candump_line(stamp, "can0", make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}), line);
  EXPECT_EQ(std::string(line, length), "(1700000000.123456) can0 123#DEADBEEF\n");
  length = format_candump_line(microseconds(5), "vcan1", make_frame(0x1 | CAN_EFF_FLAG, {}), line);
  EXPECT_EQ(std::string(line, length), "(0000000000.000005) vcan1 00000001#\n");
  length = format_candump_line(seconds(1), "can0", sample_frames()[5], line);
  EXPECT_EQ(std::string(line, length), "(0000000001.000000) can0 020#R4\n");
}

TEST(CandumpLog, RoundTripsEveryFrameKind) {
  std::stringstream log;
  const std::vector<can_frame> frames = sample_frames();
  {
    CandumpLogWriter writer(log, 128);  // small buffer: exercises the automatic flush
    for (std::size_t i = 0; i < frames.size(); ++i) {
      writer.write(seconds(1700000000) + microseconds(1000 * i), "can0", frames[i]);
    }
    EXPECT_EQ(writer.frames_written(), frames.size());
  }  // the destructor flushes
  CandumpLogReader reader(log, "memory");
  CandumpRecord record;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_TRUE(reader.next(record)) << i;
    ASSERT_TRUE(record.timestamp.has_value());
    EXPECT_EQ(*record.timestamp, seconds(1700000000) + microseconds(1000 * i));
    EXPECT_EQ(record.interface, "can0");
    expect_same(record.frame, frames[i]);
  }
  EXPECT_FALSE(reader.next(record));
}

TEST(CandumpLog, ReadsLowerCaseDirectionsAndTheScreenFormat) {
  std::istringstream text(
      "(1700000000.5) can0 1a3#de.ad.BE.ef\n"
      "\n"
      "(1700000000.123456) can1 010#r T\n"
      "(1700000000.123456)  can0  123   [4]  DE AD BE EF\n"
      "  vcan0  1F334455   [2]  0a 0B   '..'\n"
      "  can0  010   [0]  remote request\n");
  CandumpLogReader reader(text, "screen");
  CandumpRecord record;
  ASSERT_TRUE(reader.next(record));
  EXPECT_EQ(*record.timestamp, seconds(1700000000) + std::chrono::milliseconds(500));
  expect_same(record.frame, make_frame(0x1A3, {0xDE, 0xAD, 0xBE, 0xEF}));
  ASSERT_TRUE(reader.next(record));
  EXPECT_EQ(record.interface, "can1");
  EXPECT_EQ(record.direction, 'T');
  expect_same(record.frame, make_frame(0x010 | CAN_RTR_FLAG, {}));
  ASSERT_TRUE(reader.next(record));
  expect_same(record.frame, make_frame(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  ASSERT_TRUE(reader.next(record));
  EXPECT_FALSE(record.timestamp.has_value());
  expect_same(record.frame, make_frame(0x1F334455 | CAN_EFF_FLAG, {0x0A, 0x0B}));
  ASSERT_TRUE(reader.next(record));
  expect_same(record.frame, make_frame(0x010 | CAN_RTR_FLAG, {}));
  EXPECT_EQ(reader.line_number(), 6U);
  EXPECT_FALSE(reader.next(record));
}

TEST(CandumpLog, MalformedLinesNameTheirLineNumber) {
  const auto error_of = [](const std::string& content) {
    std::istringstream text(content);
    CandumpLogReader reader(text, "bad.log");
    CandumpRecord record;
    try {
      while (reader.next(record)) {
      }
    } catch (const CandumpParseError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  const std::string good = "(1700000000.000001) can0 123#00\n";
  EXPECT_EQ(error_of(good + good + "(1700000000.000001) can0 123#0\n").rfind("bad.log:3: ", 0), 0U);
  EXPECT_NE(error_of("(1700000000.000001) can0 800#00\n").find("bad.log:1:"), std::string::npos);
  EXPECT_NE(error_of("(17000.00x) can0 123#00\n").find("timestamp"), std::string::npos);
  EXPECT_NE(error_of("(1.0) can0 123#001122334455667788\n").find("more than 8"), std::string::npos);
  EXPECT_NE(error_of("(1.0) can0 123##1DEAD\n").find("CAN FD"), std::string::npos);
  EXPECT_NE(error_of("(1.0) can0 12#00\n").find("3 (11-bit) or 8"), std::string::npos);
  EXPECT_NE(error_of("(1.0) can0 123#00 extra\n").find("unexpected"), std::string::npos);
  EXPECT_NE(error_of("(1.0) can0\n").find("bad.log:1:"), std::string::npos);
  EXPECT_NE(error_of("can0 123 [3] 01 02\n").find("fewer data bytes"), std::string::npos);
}

TEST(CandumpLog, WriterToAFileFlushesOnDemand) {
  const std::filesystem::path path = scratch_directory() / "flush.log";
  CandumpLogWriter writer(path.string());
  writer.write(seconds(2), "can0", make_frame(0x042, {0x01}));
  EXPECT_EQ(std::filesystem::file_size(path), 0U);  // still buffered
  writer.flush();
  std::ifstream file(path);
  std::string line;
  ASSERT_TRUE(std::getline(file, line));
  EXPECT_EQ(line, "(0000000002.000000) can0 042#01");
  EXPECT_THROW(CandumpLogWriter("/nonexistent/dir/x.log"), std::runtime_error);
  EXPECT_THROW(CandumpLogReader("/nonexistent/dir/x.log"), std::runtime_error);
}

// can-utils converts our log to Vector ASC and back (log2asc, asc2log): a file they understand is
// one canplayer replays, and the file asc2log writes (with its direction suffix) reads back here.
TEST(CandumpLog, InterchangesWithCanUtilsConverters) {
  if (std::system("command -v log2asc >/dev/null 2>&1 && command -v asc2log >/dev/null 2>&1") !=
      0) {
    GTEST_SKIP() << "can-utils (log2asc, asc2log) not installed";
  }
  const std::filesystem::path directory = scratch_directory();
  const std::filesystem::path ours = directory / "ours.log";
  const std::filesystem::path asc = directory / "converted.asc";
  const std::filesystem::path back = directory / "back.log";
  // Data and remote frames with standard and extended ids; the ASC format has no len8_dlc.
  std::vector<can_frame> frames = sample_frames();
  frames.pop_back();
  {
    CandumpLogWriter writer(ours.string());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      writer.write(seconds(1700000000) + microseconds(250 * i), "can0", frames[i]);
    }
  }
  const std::string to_asc =
      "log2asc -I '" + ours.string() + "' -O '" + asc.string() + "' can0 >/dev/null 2>&1";
  ASSERT_EQ(std::system(to_asc.c_str()), 0) << to_asc;
  std::ifstream asc_file(asc);
  std::stringstream asc_text;
  asc_text << asc_file.rdbuf();
  EXPECT_NE(asc_text.str().find("123             Rx   d 4 DE AD BE EF"), std::string::npos)
      << asc_text.str();
  EXPECT_NE(asc_text.str().find("12345678x"), std::string::npos) << asc_text.str();

  const std::string to_log =
      "asc2log -I '" + asc.string() + "' -O '" + back.string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(to_log.c_str()), 0) << to_log;
  CandumpLogReader reader(back.string());
  CandumpRecord record;
  for (const can_frame& frame : frames) {
    ASSERT_TRUE(reader.next(record));
    EXPECT_EQ(record.interface, "can0");
    expect_same(record.frame, frame);
  }
  EXPECT_FALSE(reader.next(record));
  std::filesystem::remove_all(directory);
}

}  // namespace
}  // namespace exo::can
