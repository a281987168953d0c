#include "core/error.h"

namespace tagforge {
namespace {
std::string compose(const std::string& file, const std::string& pointer, const std::string& msg) {
  std::string out;
  if (!file.empty()) out += file + ": ";
  if (!pointer.empty()) out += pointer + ": ";
  return out + msg;
}
}  // namespace

InputError::InputError(std::string file, std::string pointer, std::string message)
    : std::runtime_error(compose(file, pointer, message)),
      file_(std::move(file)),
      pointer_(std::move(pointer)),
      message_(std::move(message)) {}

InputError InputError::withFile(const std::string& file) const {
  if (!file_.empty()) return *this;
  return InputError(file, pointer_, message_);
}

namespace detail {
void checkFailed(const char* file, int line, const std::string& what) {
  throw InternalError(std::string(file) + ":" + std::to_string(line) + ": " + what);
}
}  // namespace detail
}  // namespace tagforge
