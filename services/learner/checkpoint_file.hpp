#pragma once
// The learner's checkpoint on disk. A crash, SIGKILL or power loss at any moment leaves either
// the previous checkpoint or the new one under `path`, never a mix: the bytes go to `path.tmp`,
// which is flushed to the disk (fsync) and then renamed over `path` (rename(2) replaces the name
// atomically within a file system), and the directory is synced so the rename itself survives.
// A `path.tmp` left by a crash is never read and is replaced by the next write.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace exo::learner {

// Where the temporary copy goes.
std::string checkpoint_temp_path(const std::string& path);

// Throws std::runtime_error naming the file on any failure (the previous checkpoint stays).
// `after_partial_write` (tests only) runs once half of the bytes are in the temporary file,
// before the rest: the place a crash mid-write would hit.
void write_checkpoint_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes,
                             const std::function<void()>& after_partial_write = {});

// Throws std::runtime_error naming the file when it cannot be read.
std::vector<std::uint8_t> read_checkpoint(const std::string& path);

}  // namespace exo::learner
