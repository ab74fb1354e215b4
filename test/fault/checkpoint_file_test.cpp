// The learner's atomic checkpoint write (services/learner/checkpoint_file.hpp), directly: a
// stale temporary file from an earlier crash, and a process SIGKILLed in the middle of writing
// (deterministically: the kill is raised from inside the write, after half of the bytes), leave
// the previous checkpoint intact.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "checkpoint_file.hpp"

namespace exo::learner {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> bytes(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(seed + 31 * i);
  return b;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("exo_checkpoint_test_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(CheckpointFile, WritesReadsBackAndLeavesNoTemporaryFile) {
  const std::string path = (scratch("plain") / "learner.ckpt").string();
  const auto first = bytes(100000, 1);
  write_checkpoint_atomic(path, first);
  EXPECT_EQ(read_checkpoint(path), first);
  const auto second = bytes(5000, 2);
  write_checkpoint_atomic(path, second);
  EXPECT_EQ(read_checkpoint(path), second) << "a shorter checkpoint replaces a longer one whole";
  EXPECT_FALSE(fs::exists(checkpoint_temp_path(path)));
}

TEST(CheckpointFile, AStaleTemporaryFileIsNeitherReadNorInTheWay) {
  const std::string path = (scratch("stale") / "learner.ckpt").string();
  const auto valid = bytes(2000, 3);
  write_checkpoint_atomic(path, valid);
  std::ofstream(checkpoint_temp_path(path), std::ios::binary) << "half a checkpoint from a crash";
  EXPECT_EQ(read_checkpoint(path), valid);
  const auto next = bytes(3000, 4);
  write_checkpoint_atomic(path, next);
  EXPECT_EQ(read_checkpoint(path), next);
  EXPECT_FALSE(fs::exists(checkpoint_temp_path(path)));
}

TEST(CheckpointFile, SigkillInTheMiddleOfAWriteLeavesThePreviousCheckpoint) {
  const std::string path = (scratch("killed") / "learner.ckpt").string();
  const auto previous = bytes(4000, 5);
  write_checkpoint_atomic(path, previous);
  const auto next = bytes(1'000'000, 6);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    write_checkpoint_atomic(path, next, [] { raise(SIGKILL); });
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer must die mid-write";
  // It died with half of the new bytes in the temporary file, and the checkpoint is the old one.
  EXPECT_EQ(fs::file_size(checkpoint_temp_path(path)), next.size() / 2);
  EXPECT_EQ(read_checkpoint(path), previous);
  // The next write goes through.
  write_checkpoint_atomic(path, next);
  EXPECT_EQ(read_checkpoint(path), next);
}

TEST(CheckpointFile, AnUnwritableDirectoryIsAnErrorNamingTheFileAndTheCheckpointStays) {
  const fs::path dir = scratch("readonly");
  const std::string path = (dir / "learner.ckpt").string();
  const auto valid = bytes(100, 7);
  write_checkpoint_atomic(path, valid);
  // A directory in place of the temporary file: creating it fails like a full or read-only disk.
  fs::create_directory(checkpoint_temp_path(path));
  try {
    write_checkpoint_atomic(path, bytes(200, 8));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(checkpoint_temp_path(path)), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_checkpoint(path), valid);
  EXPECT_THROW(read_checkpoint((dir / "missing.ckpt").string()), std::runtime_error);
}

}  // namespace
}  // namespace exo::learner
