// Checkpointed, MPI-split chunked runs (checkpoint.h).
#include "core/checkpoint.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/log.h"
#include "core/mpi.h"

#include <omp.h>

namespace tagforge {
namespace {

constexpr const char* kMagic = "tagforge-checkpoint";
constexpr int kFormat = 1;
constexpr double kChunkSeconds = 2.0;
constexpr double kChunkBytes = 4.0 * 1024 * 1024;

uint64_t fnv1a(uint64_t index, std::string_view payload) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  mix(&index, sizeof index);
  mix(payload.data(), payload.size());
  return h;
}

std::string headerLine(const ChunkedRunSpec& s) {
  return std::string(kMagic) + " " + std::to_string(kFormat) + " " + s.kind + " " + s.fingerprint + " " +
         std::to_string(s.total) + "\n";
}

bool readRaw(std::FILE* f, void* p, size_t n) { return std::fread(p, 1, n, f) == n; }

// One record at the file position; false on a truncated or corrupt record.
bool readRecord(std::FILE* f, uint64_t& index, std::string& payload) {
  uint64_t len = 0, check = 0;
  if (!readRaw(f, &index, sizeof index) || !readRaw(f, &len, sizeof len)) return false;
  if (len > (uint64_t(1) << 34)) return false;  // not a length this code writes
  payload.resize(static_cast<size_t>(len));
  if (len && !readRaw(f, payload.data(), payload.size())) return false;
  if (!readRaw(f, &check, sizeof check)) return false;
  return check == fnv1a(index, payload);
}

[[noreturn]] void ioFailed(const std::string& path, const std::string& what) {
  throw InputError(path, "", "checkpoint: " + what + ": " + std::strerror(errno));
}

// Root's side: the checkpoint file, opened for appending after its finished records.
class CheckpointWriter {
 public:
  CheckpointWriter(const ChunkedRunSpec& spec, ChunkedRunResult& result) : path_(spec.checkpoint_path) {
    const std::string header = headerLine(spec);
    std::error_code ec;
    if (std::filesystem::exists(path_, ec)) {
      std::FILE* f = std::fopen(path_.c_str(), "rb");
      if (!f) ioFailed(path_, "cannot open");
      std::string line(header.size(), '\0');
      const bool same = readRaw(f, line.data(), line.size()) && line == header;
      long goodEnd = static_cast<long>(header.size());
      if (same) {
        uint64_t index = 0;
        std::string payload;
        while (result.reused < spec.total && readRecord(f, index, payload) && index == result.reused) {
          ++result.reused;
          goodEnd = std::ftell(f);
        }
      }
      std::fclose(f);
      if (same) {
        // Cut off a half-written last record, then append after the good ones.
        if (::truncate(path_.c_str(), goodEnd) != 0) ioFailed(path_, "cannot truncate");
        file_ = std::fopen(path_.c_str(), "ab");
        if (!file_) ioFailed(path_, "cannot open for appending");
        return;
      }
      result.restarted = true;
      log::warn("checkpoint " + path_ + " was written by a run with other arguments or input; starting afresh");
    }
    file_ = std::fopen(path_.c_str(), "wb");
    if (!file_) ioFailed(path_, "cannot create");
    if (std::fwrite(header.data(), 1, header.size(), file_) != header.size() || std::fflush(file_) != 0)
      ioFailed(path_, "cannot write");
  }
  ~CheckpointWriter() {
    if (file_) std::fclose(file_);
  }
  void append(uint64_t index, const std::string& payload) {
    const uint64_t len = payload.size(), check = fnv1a(index, payload);
    if (std::fwrite(&index, sizeof index, 1, file_) != 1 || std::fwrite(&len, sizeof len, 1, file_) != 1 ||
        (len && std::fwrite(payload.data(), 1, payload.size(), file_) != payload.size()) ||
        std::fwrite(&check, sizeof check, 1, file_) != 1)
      ioFailed(path_, "cannot write");
  }
  void flush() {
    if (std::fflush(file_) != 0) ioFailed(path_, "cannot write");
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

std::string packPayloads(const std::vector<std::string>& payloads) {
  std::string out;
  for (const auto& p : payloads) {
    appendU64(out, p.size());
    out += p;
  }
  return out;
}

}  // namespace

std::string checkpointPath(const std::string& outputPath) { return outputPath + ".ckpt"; }

void appendU64(std::string& out, uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
void appendF64(std::string& out, double v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
uint64_t readU64(std::string_view in, size_t& pos) {
  TF_CHECK_LE(pos + 8, in.size());
  uint64_t v = 0;
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return v;
}
double readF64(std::string_view in, size_t& pos) {
  TF_CHECK_LE(pos + 8, in.size());
  double v = 0;
  std::memcpy(&v, in.data() + pos, sizeof v);
  pos += sizeof v;
  return v;
}

ChunkedRunResult runChunked(const ChunkedRunSpec& spec,
                            const std::function<std::vector<std::string>(const std::vector<size_t>&)>& compute,
                            const std::function<void(size_t, size_t)>& progress) {
  TF_CHECK_GE(spec.total, size_t(1));
  const size_t ranks = static_cast<size_t>(mpi::size()), me = static_cast<size_t>(mpi::rank());
  // Automatic chunks: at least 4 items per thread and rank (load balance), grown toward about
  // kChunkSeconds of work (fewer barriers and flushes), capped at kChunkBytes of results (memory).
  const size_t minChunk = 4 * static_cast<size_t>(omp_get_max_threads()) * ranks;
  size_t chunk = spec.chunk > 0 ? spec.chunk : minChunk;
  ChunkedRunResult result;
  std::exception_ptr error;
  std::unique_ptr<CheckpointWriter> writer;
  if (me == 0) {
    try {
      writer = std::make_unique<CheckpointWriter>(spec, result);
    } catch (...) {
      error = std::current_exception();
    }
  }
  bool othersFailed = false;
  size_t written = 0;  // items appended by this run (rank 0)
  if (!mpi::allTrue(!error)) {
    if (error) std::rethrow_exception(error);
    throw InputError(spec.checkpoint_path, "", "checkpoint: rank 0 could not open it (its error is above)");
  }
  result.reused = static_cast<size_t>(mpi::broadcast(static_cast<uint64_t>(result.reused)));
  result.restarted = mpi::broadcast(static_cast<uint64_t>(result.restarted)) != 0;
  if (me == 0 && progress) progress(result.reused, spec.total);
  for (size_t start = result.reused; start < spec.total;) {
    const size_t end = std::min(start + chunk, spec.total);
    const auto t0 = std::chrono::steady_clock::now();
    size_t bytes = 0;
    std::vector<size_t> mine;
    for (size_t i = start + me; i < end; i += ranks) mine.push_back(i);
    std::vector<std::string> payloads;
    try {
      payloads = compute(mine);
      TF_CHECK_EQ(payloads.size(), mine.size());
    } catch (...) {
      error = std::current_exception();
    }
    if (!mpi::allTrue(!error)) {
      othersFailed = !error;
      break;
    }
    const std::vector<std::string> packed = mpi::gather(packPayloads(payloads));
    if (me == 0) {
      try {
        // Rank r's j-th payload is item start + r + j * ranks: write them back in item order.
        for (const auto& b : packed) bytes += b.size();
        std::vector<size_t> pos(ranks, 0);
        for (size_t i = start; i < end; ++i) {
          const size_t r = (i - start) % ranks;
          const std::string& buf = packed[r];
          const size_t len = static_cast<size_t>(readU64(buf, pos[r]));
          TF_CHECK_LE(pos[r] + len, buf.size());
          writer->append(i, buf.substr(pos[r], len));
          pos[r] += len;
        }
        writer->flush();
        written += end - start;
      } catch (...) {
        error = std::current_exception();
      }
    }
    result.computed += end - start;
    if (spec.chunk == 0) {  // root sizes the next chunk; every rank follows
      const double n = static_cast<double>(end - start);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double next = seconds > 0 ? n * kChunkSeconds / seconds : 4 * n;
      next = std::min({next, 4 * n, kChunkBytes / std::max(1.0, static_cast<double>(bytes) / n)});
      chunk = static_cast<size_t>(mpi::broadcast(static_cast<uint64_t>(std::max(static_cast<double>(minChunk), next))));
    }
    start = end;
    if (me == 0 && progress && !error) progress(end, spec.total);
    if (!mpi::allTrue(!error)) {
      othersFailed = !error;
      break;
    }
  }
  if (error || othersFailed) {
    // Keep a checkpoint only when it holds finished work: a run that fails on its first chunk
    // (bad input found by the solver) leaves no file behind.
    if (me == 0 && writer && result.reused + written == 0) {
      writer.reset();
      std::error_code ec;
      std::filesystem::remove(spec.checkpoint_path, ec);
    }
    if (error) std::rethrow_exception(error);
    throw InternalError("stopped: another MPI rank failed (its error is above)");
  }
  return result;
}

CheckpointReader::CheckpointReader(std::string path, size_t total) : path_(std::move(path)), total_(total) {
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_) ioFailed(path_, "cannot open for reading");
  int c = 0;
  while ((c = std::fgetc(file_)) != EOF && c != '\n') {
  }
  if (c != '\n') throw InternalError("checkpoint " + path_ + ": no header line");
  dataStart_ = std::ftell(file_);
}

CheckpointReader::~CheckpointReader() {
  if (file_) std::fclose(file_);
}

const std::string& CheckpointReader::next() {
  TF_CHECK_LT(index_, total_);
  uint64_t index = 0;
  if (!readRecord(file_, index, payload_) || index != index_)
    throw InternalError("checkpoint " + path_ + ": record " + std::to_string(index_) + " is missing or corrupt");
  ++index_;
  return payload_;
}

void CheckpointReader::rewind() {
  if (std::fseek(file_, dataStart_, SEEK_SET) != 0) ioFailed(path_, "cannot seek");
  index_ = 0;
}

}  // namespace tagforge
