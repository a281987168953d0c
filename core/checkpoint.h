#pragma once
// Resumable, MPI-split runs over N independent work items (directions of an RCS sweep, points of a
// readability map). Items run in chunks, in index order; each finished chunk is appended to a
// checkpoint file beside the output and flushed, so a killed run rerun with the same arguments
// continues after the last complete item and recomputes nothing it finished.
//
// Checkpoint file (docs/scale.md):
//   line 1 (text): "tagforge-checkpoint 1 KIND FINGERPRINT TOTAL\n"
//     KIND: what the items are ("rcs-sweep", "readability-map"); FINGERPRINT: 64 hex digits, the
//     SHA-256 the caller computed over its resolved arguments and input files; TOTAL: item count.
//   then one record per finished item, in index order 0, 1, 2, ...:
//     u64 index, u64 payload length, payload bytes, u64 FNV-1a of (index, payload)
//     (little-endian, as this machine writes it). A truncated or corrupt tail (the run was killed
//     mid-write) is cut off on resume; records before it are kept.
//
// Parameters:
//   chunk     items per chunk (>= 1; 0 = automatic: starts at 4 x threads x ranks, then sized to
//             about 2 s of work and at most 4 MiB of results per chunk)
//   total     number of items (>= 1)
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace tagforge {

// The checkpoint beside an output file: OUT.ckpt.
std::string checkpointPath(const std::string& outputPath);

struct ChunkedRunSpec {
  std::string checkpoint_path;
  std::string kind;
  std::string fingerprint;  // 64 hex digits
  size_t total = 0;
  size_t chunk = 0;
};

struct ChunkedRunResult {
  size_t reused = 0;     // items found finished in the checkpoint
  size_t computed = 0;   // items computed in this run (over all ranks)
  bool restarted = false;  // a checkpoint was there but for other arguments or input
};

// Runs items [reused, total) on every rank: each chunk's items are dealt to the ranks interleaved
// (item i of the chunk to rank i % size), compute(indices) returns one payload per index (it may
// run them in parallel), rank 0 gathers them and appends them in index order. Collective: every
// rank calls it with the same spec. progress(done, total) runs on rank 0 between chunks. An
// exception on any rank stops every rank after the chunk in flight (the checkpoint keeps what was
// finished). Only rank 0 touches the checkpoint.
ChunkedRunResult runChunked(const ChunkedRunSpec& spec,
                            const std::function<std::vector<std::string>(const std::vector<size_t>&)>& compute,
                            const std::function<void(size_t, size_t)>& progress = {});

// Reads a complete checkpoint sequentially (rank 0, after runChunked): next() yields the records
// in index order and checks that index i is the i-th record; rewind() starts over.
class CheckpointReader {
 public:
  CheckpointReader(std::string path, size_t total);
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;
  const std::string& next();  // the next record's payload (valid until the next call)
  void rewind();

 private:
  std::string path_;
  size_t total_ = 0, index_ = 0;
  long dataStart_ = 0;
  std::FILE* file_ = nullptr;
  std::string payload_;
};

// Little helpers for binary payloads.
void appendU64(std::string& out, uint64_t v);
void appendF64(std::string& out, double v);
uint64_t readU64(std::string_view in, size_t& pos);
double readF64(std::string_view in, size_t& pos);

}  // namespace tagforge
