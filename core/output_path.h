#pragma once
// Output paths are validated before any work (CONVENTIONS.md, Files): a folder given where a
// file is written, a missing or unwritable parent folder, or an output that is one of the
// inputs is bad input (exit 2) before anything is computed or written, so a long run never
// ends in "internal error: cannot move ..." and nothing (not even a checkpoint) is left behind.
#include <string>
#include <vector>

namespace tagforge {

// A file the command will write. `what` names it in the message ("map", "JUnit file").
// `inputs` are the files the command reads; the output may not be one of them.
void checkOutputFile(const std::string& path, const std::string& what, const std::vector<std::string>& inputs = {});
// A folder the command creates or fills: it may exist as a folder, not as a file; its
// parent must exist and be writable.
void checkOutputFolder(const std::string& path, const std::string& what, const std::vector<std::string>& inputs = {});

}  // namespace tagforge
