#include "shaketraj/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace shaketraj {

namespace {
// A unique temporary name next to `path` (same directory, so that rename is atomic).
std::string makeTemporary(const std::string& path, int& fd) {
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path();
  std::string name(".");
  name.append(p.filename().string()).append(".tmp.XXXXXX");
  const std::string templ = (dir / name).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  fd = ::mkstemp(buf.data());
  if (fd < 0)
    throw std::runtime_error("cannot write '" + path + "': cannot create a file in '" + dir.string() +
                             "': " + std::strerror(errno));
  // mkstemp makes the file private (0600); a result file gets the usual 0666 & ~umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, static_cast<mode_t>(0666) & ~mask);
  return std::string(buf.data());
}
}  // namespace

void writeFileAtomically(const std::string& path, const std::string& content) {
  int fd = -1;
  const std::string tmp = makeTemporary(path, fd);
  std::size_t written = 0;
  bool ok = true;
  while (written < content.size()) {
    const ssize_t w = ::write(fd, content.data() + written, content.size() - written);
    if (w < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    written += static_cast<std::size_t>(w);
  }
  const int saved = errno;
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (ok && std::rename(tmp.c_str(), path.c_str()) == 0) return;
  const int err = ok ? errno : saved;
  std::remove(tmp.c_str());
  throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err));
}

bool produceFileAtomically(const std::string& path, const std::function<bool(const std::string&)>& produce) {
  int fd = -1;
  const std::string tmp = makeTemporary(path, fd);
  ::close(fd);
  bool ok = false;
  try {
    ok = produce(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  ok = ok && std::filesystem::file_size(tmp, ec) > 0 && !ec;
  if (ok && std::rename(tmp.c_str(), path.c_str()) == 0) return true;
  std::remove(tmp.c_str());
  return false;
}

void createOutputDirectory(const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw std::runtime_error("cannot create the output directory '" + directory + "': " + ec.message());
}

}  // namespace shaketraj
