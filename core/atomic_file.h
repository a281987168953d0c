#pragma once
// Output files are written to a temporary file in the destination folder and renamed into
// place on commit(): a failed or killed run never leaves a half-written file or damages an
// earlier one (CONVENTIONS.md, Files).
#include <string>

namespace tagforge {

class AtomicFile {
 public:
  explicit AtomicFile(std::string finalPath);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& tempPath() const { return temp_; }
  const std::string& finalPath() const { return final_; }
  void commit();  // rename temp -> final; throws std::runtime_error on failure

 private:
  std::string final_, temp_;
  bool committed_ = false;
};

// Writes text atomically.
void writeFileAtomic(const std::string& path, const std::string& contents);

}  // namespace tagforge
