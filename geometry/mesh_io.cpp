// Mesh files through assimp 5.2 (see mesh_io.h).
//
// Precision: assimp is built with ai_real = float, so every format goes through float32
// coordinates (round to nearest, relative error <= 2^-24 ~ 6e-8 per coordinate). On top of that:
//   * STL (binary), PLY (binary), GLB: the file itself stores float32, nothing further is lost.
//   * OBJ: text with 9 significant digits, which reproduces every float32 exactly.
//   * 3MF: assimp's 3MF writer prints coordinates with the default 6 significant digits
//     (relative error up to 5e-6 per coordinate), and it always declares unit="millimeter"
//     whatever metres_per_unit was (so a 3MF meant for a slicer should be written with
//     metres_per_unit = 1e-3). Values with <= 6 significant digits survive exactly; the reader
//     ignores the unit attribute, so our own round trip is consistent either way.
// Part labels: one aiMesh and one child node of the root per part, both named by the label.
// They come back from OBJ ("g" groups) and GLB (mesh names). STL and PLY have no place for
// them (one part "mesh0" comes back); assimp's 3MF writer drops them, and its reader names each
// object by its id ("2", "3", ...), so 3MF keeps the split into parts but not the labels.
// Labels should hold no whitespace: OBJ group names end at the first blank.
//
// Crash isolation of the import (MeshImportIsolation::Child, the default; docs/hardening.md):
//
// | parameter                           | unit | default | valid range | what                          |
// |-------------------------------------|------|---------|-------------|-------------------------------|
// | TAGFORGE_MESH_IMPORT_TIMEOUT_S (env) | s    | 300     | > 0         | wall time the child may take  |
// | TAGFORGE_TEST_MESH_IMPORT_SLEEP_S (env, test hook) | s | 0 | >= 0 | the child sleeps first     |
//
// The child runs assimp and collect() only: no OpenMP (a forked child must not touch the
// parent's thread pools), nothing but malloc (which glibc makes safe after fork), then _exit so
// no atexit handler or static destructor of the parent runs twice. Reply over a pipe: status,
// message, the collected vertices (doubles as they are), triangles, part ids and part names.
#include "geometry/fd_io.h"
#include "geometry/mesh_io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace tagforge::geometry {
namespace {

namespace fs = std::filesystem;

struct FormatInfo {
  MeshFormat format;
  const char* extension;  // lower case, with the dot
  const char* name;       // what meshFormatName returns
  const char* exportId;   // assimp exporter id
};

// "objnomtl" is assimp's OBJ writer without the material library: the OBJ exporter proper
// ("obj") also writes NAME.mtl and a `mtllib` line pointing at it. The library would only
// hold our placeholder default materials, so we do without: one file, nothing to rename, no
// dangling reference and no stray side file (the "obj" exporter would name the .mtl after the
// temporary file).
constexpr FormatInfo kFormats[] = {
    {MeshFormat::Stl, ".stl", "stl", "stlb"},      {MeshFormat::Obj, ".obj", "obj", "objnomtl"},
    {MeshFormat::Ply, ".ply", "ply", "plyb"},      {MeshFormat::Glb, ".glb", "glb", "glb2"},
    {MeshFormat::ThreeMf, ".3mf", "3mf", "3mf"},
};

const FormatInfo& infoOf(MeshFormat f) {
  for (const auto& info : kFormats)
    if (info.format == f) return info;
  throw InternalError("unknown MeshFormat value " + std::to_string(static_cast<int>(f)));
}

std::string toLower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// aiString holds at most MAXLEN - 1 bytes (and Set() silently ignores longer strings).
constexpr size_t kMaxName = MAXLEN - 1;

aiString toAiString(const std::string& s) {
  aiString out;
  out.Set(s.substr(0, kMaxName));
  return out;
}

// Builds the scene: one aiMesh per non-empty part (with only the vertices that part uses), one
// child node of the root per mesh, one default material per mesh. The scene owns everything
// through assimp's destructors, which free arrays with delete[] and objects with delete, so
// all of it is allocated with new[] / new here.
std::unique_ptr<aiScene> buildScene(const Mesh& mesh, const std::string& path,
                                    double metres_per_unit) {
  std::vector<std::vector<size_t>> trisOfPart(mesh.partNames.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) trisOfPart[mesh.triPart[t]].push_back(t);
  std::vector<size_t> usedParts;
  for (size_t p = 0; p < trisOfPart.size(); ++p)
    if (!trisOfPart[p].empty()) usedParts.push_back(p);
  const auto numMeshes = static_cast<unsigned>(usedParts.size());

  auto scene = std::make_unique<aiScene>();
  scene->mFlags = 0;
  scene->mRootNode = new aiNode("tagforge");
  scene->mNumMeshes = numMeshes;
  scene->mMeshes = new aiMesh*[numMeshes]();
  scene->mNumMaterials = numMeshes;
  scene->mMaterials = new aiMaterial*[numMeshes]();
  aiNode* root = scene->mRootNode;
  root->mNumChildren = numMeshes;
  root->mChildren = new aiNode*[numMeshes]();

  constexpr double kFloatMax = std::numeric_limits<float>::max();
  std::vector<uint32_t> local(mesh.vertices.size(), UINT32_MAX);
  for (unsigned m = 0; m < numMeshes; ++m) {
    const std::vector<size_t>& tris = trisOfPart[usedParts[m]];
    const std::string& label = mesh.partNames[usedParts[m]];

    auto* mat = new aiMaterial();
    scene->mMaterials[m] = mat;
    const aiString matName = toAiString("default" + std::to_string(m));
    mat->AddProperty(&matName, AI_MATKEY_NAME);
    const aiColor4D white(1.0f, 1.0f, 1.0f, 1.0f);
    mat->AddProperty(&white, 1, AI_MATKEY_COLOR_DIFFUSE);

    auto* am = new aiMesh();
    scene->mMeshes[m] = am;
    am->mName = toAiString(label);
    am->mMaterialIndex = m;
    am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;

    // Local vertex numbering for this part.
    std::vector<uint32_t> globalOf;
    for (size_t t : tris)
      for (uint32_t v : mesh.triangles[t])
        if (local[v] == UINT32_MAX) {
          local[v] = static_cast<uint32_t>(globalOf.size());
          globalOf.push_back(v);
        }
    am->mNumVertices = static_cast<unsigned>(globalOf.size());
    am->mVertices = new aiVector3D[globalOf.size()];
    for (size_t i = 0; i < globalOf.size(); ++i) {
      const Vec3 p = mesh.vertices[globalOf[i]] / metres_per_unit;
      if (!(p.array().abs() <= kFloatMax).all())
        throw InputError(path, "", "cannot write mesh: vertex " + std::to_string(globalOf[i]) +
                                       " is not finite or too large for the file's float32 "
                                       "coordinates");
      am->mVertices[i] = aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()),
                                    static_cast<ai_real>(p.z()));
    }
    am->mNumFaces = static_cast<unsigned>(tris.size());
    am->mFaces = new aiFace[tris.size()];
    for (size_t f = 0; f < tris.size(); ++f) {
      aiFace& face = am->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int k = 0; k < 3; ++k) face.mIndices[k] = local[mesh.triangles[tris[f]][k]];
    }
    for (uint32_t v : globalOf) local[v] = UINT32_MAX;

    auto* node = new aiNode(label.substr(0, kMaxName));
    root->mChildren[m] = node;
    node->mParent = root;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{m};
  }
  return scene;
}

void commitOrThrow(AtomicFile& file, const std::string& path) {
  try {
    file.commit();
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("cannot write mesh: ") + e.what());
  }
}

void writeBlobAtomically(const aiExportDataBlob& blob, const std::string& path) {
  AtomicFile file(path);
  {
    std::ofstream out(file.tempPath(), std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path, "", "cannot write mesh: cannot create a temporary file " + file.tempPath());
    out.write(static_cast<const char*>(blob.data), static_cast<std::streamsize>(blob.size));
    out.close();
    if (!out) throw InputError(path, "", "cannot write mesh: writing " + file.tempPath() + " failed");
  }
  commitOrThrow(file, path);
}

Eigen::Affine3d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) e(r, c) = m[r][c];
  return Eigen::Affine3d(e);
}

// Appends the meshes of `node` and its subtree, with the node transforms applied (in double).
// This is what aiProcess_PreTransformVertices would do, but that step also joins all meshes
// that share a material into one (and names the result after nothing), losing the part labels
// of files whose parts share a material.
void collect(const aiScene& scene, const aiNode& node, const Eigen::Affine3d& parent, Mesh& out) {
  const Eigen::Affine3d xf = parent * toEigen(node.mTransformation);
  const bool flip = xf.linear().determinant() < 0;  // a reflection: keep normals on the same side
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const unsigned meshIndex = node.mMeshes[i];
    if (meshIndex >= scene.mNumMeshes || scene.mMeshes[meshIndex] == nullptr) continue;
    const aiMesh& am = *scene.mMeshes[meshIndex];
    if (am.mNumFaces == 0 || am.mVertices == nullptr) continue;
    std::string label(am.mName.C_Str());
    if (label.empty()) label = "mesh" + std::to_string(meshIndex);
    const uint32_t partId = out.part(label);
    const auto base = static_cast<uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < am.mNumVertices; ++v) {
      const aiVector3D& p = am.mVertices[v];
      out.vertices.push_back(xf * Vec3(p.x, p.y, p.z));
    }
    for (unsigned f = 0; f < am.mNumFaces; ++f) {
      const aiFace& face = am.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      uint32_t a = face.mIndices[0], b = face.mIndices[1], c = face.mIndices[2];
      if (a >= am.mNumVertices || b >= am.mNumVertices || c >= am.mNumVertices) continue;
      if (flip) std::swap(b, c);
      out.addTriangle(base + a, base + b, base + c, partId);
    }
  }
  for (unsigned i = 0; i < node.mNumChildren; ++i)
    if (node.mChildren[i] != nullptr) collect(scene, *node.mChildren[i], xf, out);
}


// What the import hands back, in either process: the triangles as collect() gathered them (file
// units, node transforms applied, not welded), or what went wrong.
struct RawImport {
  enum class Status : uint8_t { Ok = 0, InputFailure = 1, InternalFailure = 2 };
  Status status = Status::Ok;
  std::string message;  // the InputError message, or the InternalError text
  Mesh mesh;
  bool incomplete = false;  // AI_SCENE_FLAGS_INCOMPLETE
};

RawImport importInProcess(const std::string& path) {
  RawImport r;
  Assimp::Importer importer;
  // No aiProcess_PreTransformVertices: collect() applies the node transforms itself (see there).
  // No aiProcess_ValidateDataStructure either: it turns "no meshes" into a cryptic message, and
  // collect() checks every index it uses.
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr) {
    r.status = RawImport::Status::InputFailure;
    r.message = std::string("cannot read mesh: ") + importer.GetErrorString();
    return r;
  }
  if (scene->mRootNode != nullptr)
    collect(*scene, *scene->mRootNode, Eigen::Affine3d::Identity(), r.mesh);
  r.incomplete = (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0;
  return r;
}

// ---- the reply of the child: little-endian host order (same machine, same binary) ----
constexpr char kReplyMagic[8] = {'T', 'F', 'M', 'I', 'M', 'P', '0', '1'};

class ReplyWriter {
 public:
  void raw(const void* p, size_t n) { buf_.append(static_cast<const char*>(p), n); }
  void u64(uint64_t v) { raw(&v, sizeof v); }
  void str(const std::string& s) {
    u64(s.size());
    raw(s.data(), s.size());
  }
  const std::string& bytes() const { return buf_; }

 private:
  std::string buf_;
};

class ReplyReader {
 public:
  explicit ReplyReader(const std::string& buf) : buf_(buf) {}
  void raw(void* p, size_t n) {
    if (n == 0) return;  // an empty vector's data() may be null: memcpy must not see it
    if (n > buf_.size() - pos_) throw InternalError("mesh import: the importer process sent a truncated reply");
    std::memcpy(p, buf_.data() + pos_, n);
    pos_ += n;
  }
  uint64_t u64() {
    uint64_t v = 0;
    raw(&v, sizeof v);
    return v;
  }
  // A count of items of itemBytes each that must still fit in the reply (no huge allocation
  // from a garbled length).
  size_t count(size_t itemBytes) {
    const uint64_t n = u64();
    if (n > (buf_.size() - pos_) / std::max<size_t>(itemBytes, 1))
      throw InternalError("mesh import: the importer process sent an inconsistent reply");
    return static_cast<size_t>(n);
  }
  std::string str() {
    std::string s(count(1), '\0');
    raw(s.data(), s.size());
    return s;
  }
  bool atEnd() const { return pos_ == buf_.size(); }

 private:
  const std::string& buf_;
  size_t pos_ = 0;
};

std::string serialiseReply(const RawImport& r) {
  ReplyWriter w;
  w.raw(kReplyMagic, sizeof kReplyMagic);
  w.u64(static_cast<uint64_t>(r.status));
  w.u64(r.incomplete ? 1 : 0);
  w.str(r.message);
  const Mesh& m = r.mesh;
  w.u64(m.vertices.size());
  for (const Vec3& v : m.vertices) w.raw(v.data(), 3 * sizeof(double));
  w.u64(m.triangles.size());
  for (const Tri& t : m.triangles) w.raw(t.data(), sizeof(Tri));
  w.u64(m.triPart.size());
  w.raw(m.triPart.data(), m.triPart.size() * sizeof(uint32_t));
  w.u64(m.partNames.size());
  for (const std::string& name : m.partNames) w.str(name);
  return w.bytes();
}

RawImport parseReply(const std::string& buf) {
  ReplyReader rd(buf);
  char magic[sizeof kReplyMagic];
  rd.raw(magic, sizeof magic);
  if (std::memcmp(magic, kReplyMagic, sizeof magic) != 0)
    throw InternalError("mesh import: the importer process sent an unrecognised reply");
  RawImport r;
  const uint64_t status = rd.u64();
  if (status > 2) throw InternalError("mesh import: the importer process sent an unknown status");
  r.status = static_cast<RawImport::Status>(status);
  r.incomplete = rd.u64() != 0;
  r.message = rd.str();
  Mesh& m = r.mesh;
  m.vertices.resize(rd.count(3 * sizeof(double)));
  for (Vec3& v : m.vertices) rd.raw(v.data(), 3 * sizeof(double));
  m.triangles.resize(rd.count(sizeof(Tri)));
  for (Tri& t : m.triangles) rd.raw(t.data(), sizeof(Tri));
  m.triPart.resize(rd.count(sizeof(uint32_t)));
  rd.raw(m.triPart.data(), m.triPart.size() * sizeof(uint32_t));
  m.partNames.resize(rd.count(sizeof(uint64_t)));
  for (std::string& name : m.partNames) name = rd.str();
  if (!rd.atEnd()) throw InternalError("mesh import: the importer process sent trailing bytes");
  m.validate();  // indices in range, one part per triangle
  return r;
}

double envSeconds(const std::string& path, const char* name, double fallback, bool allowZero) {
  const char* s = std::getenv(name);
  if (s == nullptr || *s == '\0') return fallback;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v) || v < 0 || (!allowZero && v == 0))
    throw InputError(path, "", std::string("cannot read mesh: environment variable ") + name + "='" + s +
                                 "' is not a " + (allowZero ? "non-negative" : "positive") +
                                 " number of seconds");
  return v;
}


// The child: import, reply, _exit. Never returns.
[[noreturn]] void runImportChild(const std::string& path, int replyFd, double sleep_s) {
  int code = 0;
  try {
    if (sleep_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
    RawImport r;
    try {
      r = importInProcess(path);
    } catch (const InputError& e) {
      r = RawImport{};
      r.status = RawImport::Status::InputFailure;
      r.message = e.message();
    } catch (const std::bad_alloc&) {
      r = RawImport{};
      r.status = RawImport::Status::InputFailure;
      r.message = "cannot read mesh: the mesh importer (assimp) ran out of memory on this file";
    } catch (const std::exception& e) {
      r = RawImport{};
      r.status = RawImport::Status::InternalFailure;
      r.message = e.what();
    }
    if (!writeAllFd(replyFd, serialiseReply(r))) code = 1;
  } catch (...) {
    code = 1;
  }
  ::_exit(code);
}

// Splits the child's stderr: assimp's `ai_assert failure in FILE(LINE): EXPR` lines go into the
// error message; everything else (a sanitizer report, a warning) is passed on to our stderr.
std::string takeAssertLines(const std::string& err, std::string& rest) {
  std::string asserts;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("ai_assert failure in ", 0) == 0)
      asserts += (asserts.empty() ? "" : "; ") + line.substr(0, 300);
    else
      rest += line + "\n";
  }
  return asserts;
}

struct Pipe {
  int fd[2] = {-1, -1};
  void closeEnd(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
  ~Pipe() {
    closeEnd(0);
    closeEnd(1);
  }
};

RawImport importInChild(const std::string& path) {
  const double timeout_s = envSeconds(path, "TAGFORGE_MESH_IMPORT_TIMEOUT_S", 300.0, false);
  const double sleep_s = envSeconds(path, "TAGFORGE_TEST_MESH_IMPORT_SLEEP_S", 0.0, true);
  Pipe out, err;  // the reply, and the child's stderr
  if (::pipe2(out.fd, O_CLOEXEC) != 0 || ::pipe2(err.fd, O_CLOEXEC) != 0)
    throw InputError(path, "", std::string("cannot read mesh: cannot create a pipe to the importer process: ") +
                                   std::strerror(errno));
  std::fflush(stderr);  // nothing buffered may be written twice
  const pid_t pid = ::fork();
  if (pid < 0)
    throw InputError(path, "", std::string("cannot read mesh: cannot start the importer process: ") +
                                   std::strerror(errno));
  if (pid == 0) {
    ::dup2(err.fd[1], STDERR_FILENO);
    runImportChild(path, out.fd[1], sleep_s);
  }
  out.closeEnd(1);
  err.closeEnd(1);

  // Read both pipes until end of file (the child exited) or the deadline.
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  constexpr size_t kMaxStderr = 1 << 20;  // keep at most 1 MB of the child's stderr
  std::string reply, childErr;
  bool timedOut = false;
  char chunk[1 << 16];
  while (out.fd[0] >= 0 || err.fd[0] >= 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      timedOut = true;
      break;
    }
    pollfd pfd[2] = {{out.fd[0], POLLIN, 0}, {err.fd[0], POLLIN, 0}};  // fd -1 is ignored
    const int ready = ::poll(pfd, 2, static_cast<int>(std::min<long long>(left, 1000 * 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) break;  // cannot happen for valid fds; the wait status decides
    for (int i = 0; i < 2; ++i) {
      if (pfd[i].fd < 0 || pfd[i].revents == 0) continue;
      Pipe& p = i == 0 ? out : err;
      const ssize_t n = ::read(p.fd[0], chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {  // end of file (or an error): the child is done with it
        p.closeEnd(0);
        continue;
      }
      std::string& to = i == 0 ? reply : childErr;
      if (i == 0 || to.size() < kMaxStderr) to.append(chunk, static_cast<size_t>(n));
    }
  }
  if (timedOut) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string rest;
  const std::string asserts = takeAssertLines(childErr, rest);
  if (!rest.empty()) std::fwrite(rest.data(), 1, rest.size(), stderr);
  if (timedOut) {
    std::ostringstream os;
    os << "the mesh importer (assimp) did not finish within " << timeout_s
       << " s and was stopped: the file is malformed or too large (TAGFORGE_MESH_IMPORT_TIMEOUT_S "
          "raises the limit)";
    throw InputError(path, "", os.str());
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    throw InputError(path, "", "the mesh importer (assimp) aborted on this file: it is malformed or unsupported (signal " +
                                   std::to_string(sig) + ", " + ::strsignal(sig) +
                                   (asserts.empty() ? "" : "; assimp: " + asserts) + ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(path, "", "the mesh importer (assimp) failed on this file: it is malformed or unsupported (exit code " +
                                   std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  if (!asserts.empty()) std::fprintf(stderr, "%s\n", asserts.c_str());  // not expected: pass it on
  return parseReply(reply);
}
}  // namespace

MeshFormat meshFormatFromPath(const std::string& path) {
  const std::string ext = toLower(fs::path(path).extension().string());
  for (const auto& info : kFormats)
    if (ext == info.extension) return info.format;
  throw InputError(path, "",
                   "unknown mesh format '" + ext + "'; allowed: .stl, .obj, .ply, .glb, .3mf");
}

const char* meshFormatName(MeshFormat f) { return infoOf(f).name; }

void writeMesh(const Mesh& mesh, const std::string& path, double metres_per_unit) {
  TF_CHECK(std::isfinite(metres_per_unit) && metres_per_unit > 0);
  const FormatInfo& info = infoOf(meshFormatFromPath(path));
  mesh.validate();
  if (mesh.empty()) throw InputError(path, "", "cannot write mesh: it holds no triangles");
  {
    std::error_code ec;
    const fs::path folder = fs::path(path).parent_path();
    if (!folder.empty() && !fs::is_directory(folder, ec))
      throw InputError(path, "", "cannot write mesh: folder " + folder.string() + " does not exist");
  }
  const std::unique_ptr<aiScene> scene = buildScene(mesh, path, metres_per_unit);

  Assimp::Exporter exporter;
  if (info.format == MeshFormat::ThreeMf) {
    // assimp's 3MF writer zips straight to the file name it is given, bypassing the IOSystem,
    // so it cannot export to memory (ExportToBlob would leave "$blobfile.3mf" in the working
    // directory). Export to the temporary file instead; AtomicFile removes it on failure.
    AtomicFile file(path);
    if (exporter.Export(scene.get(), info.exportId, file.tempPath()) != AI_SUCCESS)
      throw InputError(path, "", std::string("cannot write mesh: ") + exporter.GetErrorString());
    std::error_code ec;
    if (!fs::is_regular_file(file.tempPath(), ec) || fs::file_size(file.tempPath(), ec) == 0)
      throw InputError(path, "", "cannot write mesh: the 3MF exporter wrote nothing");
    commitOrThrow(file, path);
    return;
  }
  // Every other format: export to memory, then write the one blob atomically.
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), info.exportId);
  if (blob == nullptr)
    throw InputError(path, "", std::string("cannot write mesh: ") + exporter.GetErrorString());
  // None of the exporters used here produces side files ("objnomtl" has no .mtl).
  TF_CHECK(blob->next == nullptr);
  writeBlobAtomically(*blob, path);
}

Mesh readMesh(const std::string& path, double metres_per_unit, MeshImportIsolation isolation) {
  TF_CHECK(std::isfinite(metres_per_unit) && metres_per_unit > 0);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "", "cannot read mesh: no such file");
  if (!fs::is_regular_file(st)) throw InputError(path, "", "cannot read mesh: not a regular file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path, "", "cannot read mesh: cannot open the file");
  }

  RawImport raw =
      isolation == MeshImportIsolation::Child ? importInChild(path) : importInProcess(path);
  if (raw.status == RawImport::Status::InputFailure) throw InputError(path, "", raw.message);
  if (raw.status == RawImport::Status::InternalFailure) throw InternalError(raw.message);
  Mesh mesh = std::move(raw.mesh);
  if (mesh.empty()) throw InputError(path, "", "mesh file holds no triangles");
  // The importer could not read everything: refuse rather than return part of the geometry.
  if (raw.incomplete) throw InputError(path, "", "cannot read mesh: the importer read it only in part");

  mesh.scale(metres_per_unit);
  for (size_t v = 0; v < mesh.vertices.size(); ++v)
    if (!mesh.vertices[v].allFinite())
      throw InputError(path, "", "cannot read mesh: vertex " + std::to_string(v) + " is not finite");
  // Join corners the file stores once per triangle (STL) or once per part. The tolerance is
  // relative (1e-9 of the size) so that it works at any scale; a file repeats a shared corner
  // bit for bit, so it only has to absorb the rounding of the unit conversion.
  const Eigen::AlignedBox3d box = mesh.bbox();
  const double size = std::max(box.diagonal().norm(),
                               std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()));
  const size_t before = mesh.numTriangles();
  mesh.weld(size > 0 ? 1e-9 * size : 1.0);
  if (mesh.empty())
    throw InputError(path, "", "mesh file holds no triangles (all " + std::to_string(before) +
                                   " are degenerate)");
  // Zero-area triangles only (collinear corners): nothing a solver could see.
  if (!(mesh.area() > 0))
    throw InputError(path, "", "mesh file holds no triangle with a non-zero area (all " + std::to_string(mesh.numTriangles()) +
                                   " are degenerate)");
  // Drop part names that lost all their triangles (degenerate ones) and renumber.
  std::vector<size_t> count(mesh.partNames.size(), 0);
  for (uint32_t p : mesh.triPart) count[p]++;
  std::vector<uint32_t> remap(mesh.partNames.size(), 0);
  std::vector<std::string> names;
  for (size_t p = 0; p < mesh.partNames.size(); ++p)
    if (count[p] > 0) {
      remap[p] = static_cast<uint32_t>(names.size());
      names.push_back(mesh.partNames[p]);
    }
  for (uint32_t& p : mesh.triPart) p = remap[p];
  mesh.partNames = std::move(names);
  return mesh;
}

}  // namespace tagforge::geometry
