#include "core/output_path.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "core/error.h"

namespace tagforge {

namespace fs = std::filesystem;

namespace {

void checkParent(const std::string& path, const std::string& what) {
  const fs::path parent = fs::path(path).parent_path();
  const fs::path dir = parent.empty() ? fs::path(".") : parent;
  std::error_code ec;
  if (!fs::exists(dir, ec))
    throw InputError(path, "", "the folder for the " + what + " does not exist (" + dir.string() + ")");
  if (!fs::is_directory(dir, ec))
    throw InputError(path, "", dir.string() + " is not a folder; cannot write the " + what + " inside it");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError(path, "", "the folder " + dir.string() + " is not writable; cannot write the " + what);
}

void checkNotAnInput(const std::string& path, const std::string& what, const std::vector<std::string>& inputs) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    if (fs::exists(in, ec) && fs::equivalent(path, in, ec))
      throw InputError(path, "", "the " + what + " would overwrite the input " + in + "; choose another output path");
  }
}

}  // namespace

void checkOutputFile(const std::string& path, const std::string& what, const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError(path, "", "empty path for the " + what);
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(path, "", "is a folder; give the path of the " + what + " to write (e.g. " +
                                   (fs::path(path) / "out").string() + ")");
  if (!path.empty() && path.back() == '/')
    throw InputError(path, "", "ends in '/'; give the path of the " + what + " to write, not a folder");
  checkParent(path, what);
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0)
    throw InputError(path, "", "exists and is not writable; cannot replace the " + what);
  checkNotAnInput(path, what, inputs);
}

void checkOutputFolder(const std::string& path, const std::string& what, const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError(path, "", "empty path for the " + what);
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw InputError(path, "", "exists and is not a folder; the " + what + " is a folder");
  if (fs::is_directory(path, ec)) {
    if (::access(path.c_str(), W_OK | X_OK) != 0)
      throw InputError(path, "", "the folder is not writable; cannot write the " + what);
  } else {
    std::string p = path;
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    checkParent(p, what);
  }
  for (const auto& in : inputs)
    if (!in.empty() && fs::exists(in, ec) && fs::exists(path, ec) && fs::equivalent(path, in, ec))
      throw InputError(path, "", "the " + what + " is the input " + in);
}

}  // namespace tagforge
