#include "g2n/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace g2n::io {

namespace fs = std::filesystem;

namespace {
fs::path tempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = path.stem().string();
  return path.parent_path() / ("." + stem + ".tmp" + std::to_string(::getpid()) + "_" +
                               std::to_string(counter++) + path.extension().string());
}

void ensureParent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec)
      throw std::runtime_error(parent.string() + ": cannot create directory: " + ec.message());
  }
}
}  // namespace

void writeViaTempFile(const fs::path& path, const std::function<void(const fs::path&)>& write_to) {
  ensureParent(path);
  const fs::path tmp = tempPathFor(path);
  try {
    write_to(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot move temporary file into place");
  }
}

void writeFileAtomic(const fs::path& path, std::string_view content) {
  writeViaTempFile(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  });
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path.string() + ": read failed");
  return ss.str();
}

}  // namespace g2n::io
