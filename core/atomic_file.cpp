#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace tagforge {

AtomicFile::AtomicFile(std::string finalPath) : final_(std::move(finalPath)) {
  static std::atomic<unsigned> counter{0};
  namespace fs = std::filesystem;
  const fs::path p(final_);
  // Keep the extension last: exporters such as assimp pick the format from it.
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `"." + std::string(...)`.
  std::string name(1, '.');
  name += p.stem().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += '_';
  name += std::to_string(counter++);
  name += p.extension().string();
  temp_ = (p.parent_path() / name).string();
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, final_, ec);
  if (ec) throw std::runtime_error("cannot move " + temp_ + " to " + final_ + ": " + ec.message());
  committed_ = true;
}

void writeFileAtomic(const std::string& path, const std::string& contents) {
  AtomicFile f(path);
  {
    std::ofstream out(f.tempPath(), std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << contents;
    if (!out.flush()) throw std::runtime_error("cannot write " + path);
  }
  f.commit();
}

}  // namespace tagforge
