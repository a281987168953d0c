// unionPieces in a freshly started process (see geometry/solid.h for why): the parent writes the
// pieces to the helper's stdin and reads the Solid from its stdout, in a plain binary layout
// (same machine, same build: native byte order). The helper is the tagforge executable itself,
// started with posix_spawn (no fork of a process that may hold OpenMP threads).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "geometry/fd_io.h"
#include "geometry/solid.h"

extern char** environ;

namespace tagforge::geometry {
namespace {

std::mutex gMutex;
std::string gHelper;

// ---- byte stream
struct Writer {
  std::string bytes;
  template <class T>
  void pod(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void str(const std::string& s) {
    pod<uint64_t>(s.size());
    bytes.append(s);
  }
  void mesh(const Mesh& m) {
    pod<uint64_t>(m.vertices.size());
    for (const Vec3& v : m.vertices) pod(std::array<double, 3>{v.x(), v.y(), v.z()});
    pod<uint64_t>(m.triangles.size());
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      pod(m.triangles[t]);
      pod(m.triPart[t]);
    }
    pod<uint64_t>(m.partNames.size());
    for (const auto& n : m.partNames) str(n);
  }
};

struct Reader {
  const std::string& bytes;
  size_t at = 0;
  template <class T>
  T pod() {
    if (at + sizeof(T) > bytes.size()) throw InternalError("unionPieces helper: truncated stream");
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  size_t count() {
    const auto n = pod<uint64_t>();
    if (n > bytes.size()) throw InternalError("unionPieces helper: bad count in stream");
    return static_cast<size_t>(n);
  }
  std::string str() {
    const size_t n = count();
    if (at + n > bytes.size()) throw InternalError("unionPieces helper: truncated stream");
    std::string s = bytes.substr(at, n);
    at += n;
    return s;
  }
  Mesh mesh() {
    Mesh m;
    m.vertices.resize(count());
    for (Vec3& v : m.vertices) {
      const auto a = pod<std::array<double, 3>>();
      v = Vec3(a[0], a[1], a[2]);
    }
    const size_t nt = count();
    m.triangles.resize(nt);
    m.triPart.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
      m.triangles[t] = pod<Tri>();
      m.triPart[t] = pod<uint32_t>();
    }
    m.partNames.resize(count());
    for (auto& n : m.partNames) n = str();
    return m;
  }
};

void writeAll(int fd, const std::string& s) {
  if (!writeAllFd(fd, s)) throw InternalError(std::string("unionPieces helper: write failed: ") + std::strerror(errno));
}

std::string readAll(int fd) {
  std::string s;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    s.append(buf, static_cast<size_t>(n));
  }
  return s;
}

enum : uint8_t { kOk = 0, kInternal = 1, kInput = 2 };

Solid unionInHelper(const std::string& exe, const std::vector<SolidPiece>& pieces) {
  Writer w;
  w.pod<uint64_t>(pieces.size());
  for (const auto& p : pieces) {
    w.mesh(p.mesh);
    w.str(p.material);
    w.pod(p.density);
  }
  int in[2], out[2];
  if (::pipe(in) != 0) throw InternalError("unionPieces helper: pipe failed");
  if (::pipe(out) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    throw InternalError("unionPieces helper: pipe failed");
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], 0);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  for (int fd : {in[0], in[1], out[0], out[1]}) posix_spawn_file_actions_addclose(&fa, fd);
  const std::string level = std::to_string(static_cast<int>(log::level()));
  std::vector<char*> argv{const_cast<char*>(exe.c_str()), const_cast<char*>(kSolidHelperArg),
                          const_cast<char*>(level.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(in[0]);
  ::close(out[1]);
  if (rc != 0) {
    ::close(in[1]);
    ::close(out[0]);
    throw InternalError("unionPieces helper: cannot start " + exe + ": " + std::strerror(rc));
  }
  // The helper reads all its input before it writes anything, so writing first cannot deadlock.
  // SIGPIPE would kill us if the helper died early: ignore it for this write.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old);
  std::string reply;
  try {
    writeAll(in[1], w.bytes);
  } catch (const InternalError&) {
    // The helper died; its status below says why.
  }
  ::close(in[1]);
  sigaction(SIGPIPE, &old, nullptr);
  reply = readAll(out[0]);
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw InternalError("unionPieces helper (" + exe + ") died with signal " + std::to_string(WTERMSIG(status)));
  Reader r{reply};
  const auto kind = r.pod<uint8_t>();
  if (kind == kInternal) throw InternalError(r.str());
  if (kind == kInput) {
    std::string file = r.str(), pointer = r.str();
    throw InputError(file, pointer, r.str());
  }
  if (kind != kOk) throw InternalError("unionPieces helper: bad reply");
  Solid s;
  s.mesh = r.mesh();
  SolidReport& rep = s.report;
  rep.closed = r.pod<bool>();
  rep.manifold = r.pod<bool>();
  rep.self_intersecting = r.pod<bool>();
  rep.outward = r.pod<bool>();
  rep.volume_m3 = r.pod<double>();
  rep.mass_kg = r.pod<double>();
  rep.materials.resize(r.count());
  for (auto& m : rep.materials) {
    m.material = r.str();
    m.density = r.pod<double>();
    m.volume_m3 = r.pod<double>();
    m.mass_kg = r.pod<double>();
  }
  return s;
}

}  // namespace

void setSolidHelperExecutable(const std::string& path) {
  std::lock_guard<std::mutex> lock(gMutex);
  gHelper = path;
}

Solid unionPieces(const std::vector<SolidPiece>& pieces) {
  std::string exe;
  {
    std::lock_guard<std::mutex> lock(gMutex);
    exe = gHelper;
  }
  if (exe.empty() || pieces.empty()) return unionPiecesInProcess(pieces);
  return unionInHelper(exe, pieces);
}

int solidHelperMain() {
  const std::string input = readAll(0);
  Writer w;
  try {
    Reader r{input};
    std::vector<SolidPiece> pieces(r.count());
    for (auto& p : pieces) {
      p.mesh = r.mesh();
      p.material = r.str();
      p.density = r.pod<double>();
    }
    const Solid s = unionPiecesInProcess(pieces);
    w.pod<uint8_t>(kOk);
    w.mesh(s.mesh);
    const SolidReport& rep = s.report;
    w.pod(rep.closed);
    w.pod(rep.manifold);
    w.pod(rep.self_intersecting);
    w.pod(rep.outward);
    w.pod(rep.volume_m3);
    w.pod(rep.mass_kg);
    w.pod<uint64_t>(rep.materials.size());
    for (const auto& m : rep.materials) {
      w.str(m.material);
      w.pod(m.density);
      w.pod(m.volume_m3);
      w.pod(m.mass_kg);
    }
  } catch (const InputError& e) {
    w.bytes.clear();
    w.pod<uint8_t>(kInput);
    w.str(e.file());
    w.str(e.pointer());
    w.str(e.message());
  } catch (const std::exception& e) {
    w.bytes.clear();
    w.pod<uint8_t>(kInternal);
    w.str(e.what());
  }
  try {
    writeAll(1, w.bytes);
  } catch (const InternalError&) {
    return 3;
  }
  return 0;
}

}  // namespace tagforge::geometry
