#pragma once
// [hardening] Shared helpers of the fuzz targets. The contract under test: any input either
// parses or raises tagforge::InputError (exit code 2 in the CLI). Any other exception would be
// an "internal error" (exit 3) for a user's typo, so it aborts and the fuzzer reports it; so do
// crashes, sanitizer findings, leaks and hangs.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/log.h"

namespace tagforge::fuzz {

// One private folder per process (parallel fuzz jobs must not share files), removed at exit.
inline const std::filesystem::path& tempDir() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      std::string tmpl = (std::filesystem::temp_directory_path() / "tagforge_fuzz_XXXXXX").string();
      if (::mkdtemp(tmpl.data()) == nullptr) {
        std::perror("mkdtemp");
        std::abort();
      }
      path = tmpl;
      log::setLevel(log::Level::Quiet);  // warnings about odd inputs are expected by the thousand
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static Dir dir;
  return dir.path;
}

inline std::string writeTemp(const std::string& name, std::string_view bytes) {
  const std::string path = (tempDir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// Runs body; InputError is the expected outcome for bad input, anything else aborts.
template <class F>
void expectInputErrorOnly(const char* what, F&& body) {
  try {
    body();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: not an InputError: %s\n", what, e.what());
    std::abort();
  }
}

// The bytes as JSON, or nullopt-like discarded value when they do not parse (loadJsonFile
// turns that into an InputError; nothing beyond the parser would run).
inline bool parseJson(std::string_view bytes, Json& out) {
  out = Json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/false);
  return !out.is_discarded();
}

}  // namespace tagforge::fuzz
