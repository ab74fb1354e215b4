#include "checkpoint_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace exo::learner {
namespace {

std::runtime_error io_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

// Writes all of [data, data + size) to fd, retrying short writes and EINTR.
void write_all(int fd, const std::uint8_t* data, std::size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw io_error("cannot write checkpoint", path);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

// Closes the descriptor on every path out of write_checkpoint_atomic.
struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string checkpoint_temp_path(const std::string& path) { return path + ".tmp"; }

void write_checkpoint_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes,
                             const std::function<void()>& after_partial_write) {
  const std::string tmp = checkpoint_temp_path(path);
  {
    FileDescriptor file{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
    if (file.fd < 0) throw io_error("cannot create checkpoint", tmp);
    const std::size_t half = bytes.size() / 2;
    write_all(file.fd, bytes.data(), half, tmp);
    if (after_partial_write) after_partial_write();
    write_all(file.fd, bytes.data() + half, bytes.size() - half, tmp);
    if (::fsync(file.fd) != 0) throw io_error("cannot flush checkpoint", tmp);
    const int fd = file.fd;
    file.fd = -1;
    if (::close(fd) != 0) throw io_error("cannot close checkpoint", tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) throw io_error("cannot rename checkpoint onto", path);
  // The rename is an entry of the directory: sync it too, or a power loss may undo it.
  std::string directory = std::filesystem::path(path).parent_path().string();
  if (directory.empty()) directory = ".";
  FileDescriptor dir{::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dir.fd >= 0) ::fsync(dir.fd);  // best effort: some file systems refuse fsync on a directory
}

std::vector<std::uint8_t> read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read checkpoint " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace exo::learner
